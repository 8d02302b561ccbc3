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
  std::vector<semap::ParamSpec> parameters() const override {
    return {
        semap::ParamSpec::integer("max_placements", 4, 1, 64, "at most this many placements (waypoints) per partition"),
        semap::ParamSpec::integer("max_states", 0, 0, 1e15,
                                  "if > 0, at most this many flat states n*(n+1)^objects per partition"),
        semap::ParamSpec::real("max_link_distance", 0, 0, 1e6,
                               "never merge clusters farther apart than this (metres); 0 = no limit"),
        semap::ParamSpec::choice("linkage", "average", {"average", "single", "complete"},
                                 "distance between two clusters: mean, least or greatest travel distance"),
    };
  }
  std::vector<semap::world::Partition> partition(const semap::world::WorldModel& world) override {
    semap::world::ClusterOptions options;
    if (params_.has("max_placements")) options.maxPlacements = static_cast<int>(params_.getInt("max_placements"));
    if (params_.has("max_states")) options.maxStates = params_.getInt("max_states");
    if (params_.has("max_link_distance")) options.maxLinkDistance = params_.getReal("max_link_distance");
    if (params_.has("linkage")) options.linkage = params_.getString("linkage");
    if (options.maxStates > 0 && semap::world::partitionStateCount(1, static_cast<int>(world.objects.size())) > options.maxStates)
      throw semap::InputError("cluster: max_states = " + std::to_string(options.maxStates) +
                              " is below the states of a single placement (" +
                              std::to_string(semap::world::partitionStateCount(1, static_cast<int>(world.objects.size()))) + ")");
    return semap::world::partitionByClusters(world, options);
  }
};

}  // namespace

SEMAP_EXPORT_PLUGIN(ClusterPartitioner, "cluster", "partitioner", "1.0",
                    "clusters placements by travel distance under a bound on placements/states per partition");
