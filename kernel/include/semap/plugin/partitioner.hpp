#pragma once
/// @file The Partitioner category: split a world into the partitions, each
/// solved as one POMDP-IR.

#include <vector>

#include "semap/plugin/plugin.hpp"
#include "semap/world/world_model.hpp"

namespace semap {

/// The partitioner plugin category (see docs/plugin-guide.md).
class SEMAP_VISIBLE Partitioner : public Plugin {
 public:
  /// Defined in libsemap (the key function).
  ~Partitioner() override;
  /// Every placement must end up in exactly one partition; the kernel checks
  /// this and refuses a result that breaks it.
  virtual std::vector<world::Partition> partition(const world::WorldModel& world) = 0;
};

}  // namespace semap
