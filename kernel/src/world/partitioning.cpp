#include "semap/world/partitioning.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <set>

namespace semap::world {

std::vector<Partition> partitionByRooms(const WorldModel& world) {
  std::vector<Partition> out;
  for (size_t r = 0; r < world.rooms.size(); ++r) {
    auto members = world.placementsIn(static_cast<int>(r));
    if (members.empty()) continue;
    out.push_back({world.rooms[r].name, members, {}});
  }
  return out;
}

std::vector<Partition> partitionWhole(const WorldModel& world) {
  Partition p;
  p.name = "whole";
  for (size_t i = 0; i < world.placements.size(); ++i) p.placements.push_back(static_cast<int>(i));
  if (p.placements.empty()) return {};
  return {p};
}

long long partitionStateCount(int placements, int objects) {
  if (placements <= 0) return 0;
  long long states = placements;
  for (int i = 0; i < objects; ++i) {
    if (states > LLONG_MAX / (placements + 1)) return LLONG_MAX;
    states *= placements + 1;
  }
  return states;
}

std::vector<ParamSpec> clusterParameters() {
  return {
      ParamSpec::integer("max_placements", 4, 1, 64, "at most this many placements (waypoints) per partition"),
      ParamSpec::integer("max_states", 0, 0, 1e15, "if > 0, at most this many flat states n*(n+1)^objects per partition"),
      ParamSpec::real("max_link_distance", 0, 0, 1e6,
                      "never merge clusters farther apart than this (metres); 0 = no limit"),
      ParamSpec::choice("linkage", "average", {"average", "single", "complete"},
                        "distance between two clusters: mean, least or greatest travel distance"),
  };
}

std::optional<ParameterProblem> checkClusterOptions(const WorldModel& world, const ClusterOptions& options) {
  const long long single = partitionStateCount(1, static_cast<int>(world.objects.size()));
  if (options.maxStates > 0 && single > options.maxStates)
    return ParameterProblem{
        "max_states", "max_states = " + std::to_string(options.maxStates) +
                          " is below the states of a single placement (" +
                          // the count saturates at the largest long long: past it, say so
                          (single == LLONG_MAX ? "2 x 2^" + std::to_string(world.objects.size()) + ", more than 9.2e18,"
                                               : std::to_string(single)) +
                          " with " + std::to_string(world.objects.size()) + " objects)"};
  return std::nullopt;
}

namespace {

using Cluster = std::vector<int>;

struct Clustering {
  const WorldModel& world;
  const ClusterOptions& options;
  std::vector<std::vector<double>> d;  // travel distances between placements

  bool fits(size_t size) const {
    if (static_cast<int>(size) > options.maxPlacements) return false;
    if (options.maxStates > 0 &&
        partitionStateCount(static_cast<int>(size), static_cast<int>(world.objects.size())) > options.maxStates)
      return false;
    return true;
  }

  double link(const Cluster& a, const Cluster& b) const {
    double best = options.linkage == "single" ? std::numeric_limits<double>::infinity() : 0.0;
    double sum = 0;
    for (int p : a)
      for (int q : b) {
        double x = d[p][q];
        sum += x;
        if (options.linkage == "single") best = std::min(best, x);
        else best = std::max(best, x);
      }
    if (options.linkage == "average") return sum / static_cast<double>(a.size() * b.size());
    return best;
  }

  // Splits a cluster that does not fit: the farthest pair seeds two halves,
  // every other placement joins the nearer seed (ties: the first), recursively.
  void split(const Cluster& c, std::vector<Cluster>& out) const {
    if (c.size() <= 1 || fits(c.size())) {
      out.push_back(c);
      return;
    }
    int s1 = c[0], s2 = c[1];
    double far = -1;
    for (size_t i = 0; i < c.size(); ++i)
      for (size_t j = i + 1; j < c.size(); ++j)
        if (d[c[i]][c[j]] > far) {
          far = d[c[i]][c[j]];
          s1 = c[i];
          s2 = c[j];
        }
    Cluster a, b;
    for (int p : c) {
      if (p == s1) a.push_back(p);
      else if (p == s2) b.push_back(p);
      else if (d[p][s1] <= d[p][s2]) a.push_back(p);
      else b.push_back(p);
    }
    // keep the halves balanced enough that each can fit: move the farthest
    // members of the larger half to the other while it is more than one larger
    auto balance = [&](Cluster& big, Cluster& small, int seedSmall) {
      while (big.size() > small.size() + 1 && !fits(big.size())) {
        auto it = std::min_element(big.begin(), big.end(), [&](int x, int y) { return d[x][seedSmall] < d[y][seedSmall]; });
        small.push_back(*it);
        big.erase(it);
      }
    };
    if (a.size() > b.size()) balance(a, b, s2);
    else balance(b, a, s1);
    split(a, out);
    split(b, out);
  }
};

}  // namespace

std::vector<Partition> partitionByClusters(const WorldModel& world, const ClusterOptions& options) {
  const size_t n = world.placements.size();
  Clustering cl{world, options, std::vector<std::vector<double>>(n, std::vector<double>(n, 0.0))};
  const std::vector<double> travel = world.travelDistances();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) cl.d[i][j] = cl.d[j][i] = travel[i * n + j];

  // 1. rooms, split where they do not fit
  std::vector<Cluster> clusters;
  for (size_t r = 0; r < world.rooms.size(); ++r) {
    auto members = world.placementsIn(static_cast<int>(r));
    if (!members.empty()) cl.split(members, clusters);
  }
  // 2. agglomerate: merge the closest pair whose union fits, until none does
  for (;;) {
    double best = std::numeric_limits<double>::infinity();
    size_t bi = 0, bj = 0;
    for (size_t i = 0; i < clusters.size(); ++i)
      for (size_t j = i + 1; j < clusters.size(); ++j) {
        if (!cl.fits(clusters[i].size() + clusters[j].size())) continue;
        double l = cl.link(clusters[i], clusters[j]);
        if (!std::isfinite(l)) continue;
        if (options.maxLinkDistance > 0 && l > options.maxLinkDistance) continue;
        if (l < best - 1e-12) {
          best = l;
          bi = i;
          bj = j;
        }
      }
    if (!std::isfinite(best)) break;
    clusters[bi].insert(clusters[bi].end(), clusters[bj].begin(), clusters[bj].end());
    clusters.erase(clusters.begin() + static_cast<long>(bj));
  }
  // 3. order and name: by first placement; names from the rooms covered
  for (auto& c : clusters) std::sort(c.begin(), c.end());
  std::sort(clusters.begin(), clusters.end(), [](const Cluster& a, const Cluster& b) { return a.front() < b.front(); });
  std::map<int, int> clustersPerRoom;  // how many clusters hold some placement of a room
  for (const auto& c : clusters) {
    std::set<int> rooms;
    for (int p : c) rooms.insert(world.placements[p].room);
    for (int r : rooms) ++clustersPerRoom[r];
  }
  std::map<int, int> partIndex;
  std::vector<Partition> out;
  std::set<std::string> used;
  for (const auto& c : clusters) {
    std::vector<int> rooms;
    for (int p : c)
      if (std::find(rooms.begin(), rooms.end(), world.placements[p].room) == rooms.end()) rooms.push_back(world.placements[p].room);
    std::string name;
    for (int r : rooms) {
      std::string part = world.rooms[r].name;
      if (clustersPerRoom[r] > 1) part += "_" + std::to_string(++partIndex[r]);
      name += (name.empty() ? "" : "+") + part;
    }
    while (used.count(name)) name += "'";
    used.insert(name);
    out.push_back({name, c, {}});
  }
  return out;
}

bool taskHandsOff(const WorldModel& world, const Partition& partition) {
  if (world.objective.kind != Objective::Kind::Task) return false;
  auto inside = [&](int q) {
    return std::find(partition.placements.begin(), partition.placements.end(), q) != partition.placements.end();
  };
  const auto& carried = world.objects.at(static_cast<size_t>(world.objective.carried)).placements;
  const auto& target = world.objects.at(static_cast<size_t>(world.objective.target)).placements;
  return std::any_of(carried.begin(), carried.end(), inside) &&
         std::any_of(target.begin(), target.end(), [&](int q) { return !inside(q); });
}

std::vector<size_t> partitionStateFactorSizes(const WorldModel& world, const Partition& partition) {
  auto inside = [&](int q) {
    return std::find(partition.placements.begin(), partition.placements.end(), q) != partition.placements.end();
  };
  std::vector<size_t> sizes{partition.placements.size()};
  for (const auto& o : world.objects) {
    const size_t here = static_cast<size_t>(std::count_if(o.placements.begin(), o.placements.end(), inside));
    if (here > 0) sizes.push_back(here + 1);
  }
  if (world.objective.kind == Objective::Kind::Task) sizes.push_back(taskHandsOff(world, partition) ? 5 : 3);
  return sizes;
}

std::optional<std::string> tooManyStates(const WorldModel& world, const Partition& partition, size_t maxStates) {
  size_t joint = 1;
  std::string text;
  for (size_t k : partitionStateFactorSizes(world, partition)) {
    joint = joint > maxStates ? joint : joint * k;
    text += (text.empty() ? "" : " x ") + std::to_string(k);
  }
  if (joint <= maxStates) return std::nullopt;
  return "partition '" + partition.name + "' has more than " + std::to_string(maxStates) + " joint states (" + text +
         (world.objective.kind == Objective::Kind::Task ? " values of robot_at, the object factors and the gripper"
                                                        : " values of robot_at and the object factors") +
         "); split it into smaller partitions (`partition NAME { ... }` or `partitions by ...`, "
         "docs/dsl-reference.md; a partitioner plugin's by its parameters, e.g. cluster's max_states: "
         "semap plugins --category partitioner)";
}

bool mayHoldAnObject(const WorldModel& world, const Partition& partition) {
  for (const auto& o : world.objects)
    for (int q : o.placements)
      if (std::find(partition.placements.begin(), partition.placements.end(), q) != partition.placements.end())
        return true;
  return false;
}

std::optional<std::string> checkPartitions(const WorldModel& world, const std::vector<Partition>& partitions) {
  std::vector<int> owner(world.placements.size(), -1);
  std::set<std::string> names;
  for (size_t k = 0; k < partitions.size(); ++k) {
    const auto& p = partitions[k];
    if (!names.insert(p.name).second) return "two partitions are named '" + p.name + "'";
    if (p.placements.empty()) return "partition '" + p.name + "' has no placements";
    for (int q : p.placements) {
      if (q < 0 || static_cast<size_t>(q) >= world.placements.size())
        return "partition '" + p.name + "' holds placement index " + std::to_string(q) + ", which does not exist";
      if (owner[q] >= 0)
        return "placement '" + world.placements[q].name + "' is in two partitions: '" + partitions[owner[q]].name +
               "' and '" + p.name + "'";
      owner[q] = static_cast<int>(k);
    }
  }
  for (size_t q = 0; q < owner.size(); ++q)
    if (owner[q] < 0) return "placement '" + world.placements[q].name + "' is in no partition";
  return std::nullopt;
}

}  // namespace semap::world
