// Partitions by travel distance under a bound on the size of each POMDP:
// a room too large for the bound is split (its farthest placements seed two
// halves), then the closest clusters (average, single or complete linkage of
// travel distances, through doors) are merged while the union fits, so a
// one-placement room joins its nearest neighbour.

#include "semap/core/error.hpp"
#include "semap/plugin/descriptor.hpp"
#include "semap/plugin/partitioner.hpp"
#include "semap/world/partitioning.hpp"

namespace {

class ClusterPartitioner : public semap::Partitioner {
 public:
  semap::PluginInfo info() const override {
    return {"cluster", semap::Category::Partitioner, "1.0",
            "clusters placements by travel distance under a bound on placements/states per partition"};
  }
  std::vector<semap::ParamSpec> parameters() const override { return semap::world::clusterParameters(); }
  std::vector<semap::world::Partition> partition(const semap::world::WorldModel& world) override {
    semap::world::ClusterOptions options;
    if (params_.has("max_placements")) options.maxPlacements = static_cast<int>(params_.getInt("max_placements"));
    if (params_.has("max_states")) options.maxStates = params_.getInt("max_states");
    if (params_.has("max_link_distance")) options.maxLinkDistance = params_.getReal("max_link_distance");
    if (params_.has("linkage")) options.linkage = params_.getString("linkage");
    if (auto problem = semap::world::checkClusterOptions(world, options))
      throw semap::InputError("cluster: " + problem->message);
    return semap::world::partitionByClusters(world, options);
  }
};

}  // namespace

SEMAP_EXPORT_PLUGIN(ClusterPartitioner, "cluster", "partitioner", "1.0",
                    "clusters placements by travel distance under a bound on placements/states per partition");
