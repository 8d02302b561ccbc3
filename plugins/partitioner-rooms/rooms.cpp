// The paper's a-priori partitioning: one POMDP per room (rooms without
// placements are left out: they have nothing to look at).

#include "semap/plugin/descriptor.hpp"
#include "semap/plugin/partitioner.hpp"
#include "semap/world/partitioning.hpp"

namespace {

class RoomsPartitioner : public semap::Partitioner {
 public:
  semap::PluginInfo info() const override {
    return {"rooms", semap::Category::Partitioner, "1.0", "one partition per room (the paper's criterion)"};
  }
  std::vector<semap::world::Partition> partition(const semap::world::WorldModel& world) override {
    return semap::world::partitionByRooms(world);
  }
};

}  // namespace

SEMAP_EXPORT_PLUGIN(RoomsPartitioner, "rooms", "partitioner", "1.0", "one partition per room (the paper's criterion)");
