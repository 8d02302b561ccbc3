// A single partition holding every placement: the flat model of the whole
// house, for comparison with the partitioned ones.

#include "semap/plugin/descriptor.hpp"
#include "semap/plugin/partitioner.hpp"
#include "semap/world/partitioning.hpp"

namespace {

class WholePartitioner : public semap::Partitioner {
 public:
  semap::PluginInfo info() const override {
    return {"whole", semap::Category::Partitioner, "1.0", "a single partition: the flat model of the house"};
  }
  std::vector<semap::world::Partition> partition(const semap::world::WorldModel& world) override {
    return semap::world::partitionWhole(world);
  }
};

}  // namespace

SEMAP_EXPORT_PLUGIN(WholePartitioner, "whole", "partitioner", "1.0", "a single partition: the flat model of the house");
