// The partitioning criteria, directly and through their plugins.

#include <gtest/gtest.h>

#include <filesystem>

#include "semap/compile/compiler.hpp"
#include "semap/core/error.hpp"
#include "semap/dsl/loader.hpp"
#include "semap/plugin/config.hpp"
#include "semap/plugin/loader.hpp"
#include "semap/world/partitioning.hpp"

namespace {

using semap::world::Partition;
using semap::world::WorldModel;

WorldModel load(const std::string& relative) {
  return semap::dsl::loadWorldOrThrow(std::string(SEMAP_SOURCE_DIR) + "/" + relative);
}

WorldModel fromText(const std::string& text) {
  semap::DiagnosticSink sink;
  WorldModel w = semap::dsl::loadWorldFromString(text, "inline.world", sink);
  EXPECT_FALSE(sink.hasErrors()) << sink.renderToString();
  return w;
}

std::vector<std::string> names(const WorldModel& w, const Partition& p) {
  std::vector<std::string> out;
  for (int q : p.placements) out.push_back(w.placements[q].name);
  return out;
}

TEST(Partitioners, RoomsGivesOnePerRoom) {
  WorldModel w = load("examples/apartment/house.world");
  auto parts = semap::world::partitionByRooms(w);
  ASSERT_EQ(parts.size(), 4u);
  EXPECT_EQ(parts[0].name, "kitchen");
  EXPECT_EQ(names(w, parts[1]), (std::vector<std::string>{"coffee_table", "sideboard", "bookshelf"}));
  EXPECT_EQ(parts[2].name, "dining_room");
  EXPECT_EQ(parts[2].placements.size(), 1u);
  EXPECT_FALSE(semap::world::checkPartitions(w, parts));
}

TEST(Partitioners, RoomsSkipsEmptyRooms) {
  WorldModel w = load("examples/apartment/carry_g.world");
  auto parts = semap::world::partitionByRooms(w);
  ASSERT_EQ(parts.size(), 3u);  // Table 3: the bedroom has no placements
  EXPECT_FALSE(semap::world::checkPartitions(w, parts));
}

TEST(Partitioners, WholeIsOnePartition) {
  WorldModel w = load("examples/apartment/house.world");
  auto parts = semap::world::partitionWhole(w);
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0].placements.size(), 8u);
  EXPECT_FALSE(semap::world::checkPartitions(w, parts));
}

TEST(Partitioners, ClusterMergesTheOnePlacementDiningRoomWithTheKitchen) {
  WorldModel w = load("examples/apartment/house.world");
  semap::world::ClusterOptions o;
  o.maxPlacements = 3;
  auto parts = semap::world::partitionByClusters(w, o);
  EXPECT_FALSE(semap::world::checkPartitions(w, parts));
  ASSERT_EQ(parts.size(), 3u);
  EXPECT_EQ(parts[0].name, "kitchen+dining_room");
  EXPECT_EQ(names(w, parts[0]), (std::vector<std::string>{"kitchen_table", "kitchen_cabinet", "dining_table"}));
  EXPECT_EQ(parts[1].name, "living_room");
  EXPECT_EQ(parts[2].name, "bedroom");
}

TEST(Partitioners, ClusterSplitsALargeOpenPlanRoom) {
  // one hall of six placements in two groups 10 m apart, and a closet with one
  WorldModel w = fromText(R"(
    room hall {
      placement a1 at (0, 0) placement a2 at (1, 0) placement a3 at (0, 1)
      placement b1 at (10, 0) placement b2 at (11, 0) placement b3 at (10, 1)
    }
    room closet { placement c1 at (12, 3) }
    door hall -- closet at (11, 2)
    object x volume 1 l
  )");
  semap::world::ClusterOptions o;
  o.maxPlacements = 4;
  auto parts = semap::world::partitionByClusters(w, o);
  EXPECT_FALSE(semap::world::checkPartitions(w, parts));
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(names(w, parts[0]), (std::vector<std::string>{"a1", "a2", "a3"}));
  EXPECT_EQ(names(w, parts[1]), (std::vector<std::string>{"b1", "b2", "b3", "c1"}));
  EXPECT_EQ(parts[0].name, "hall_1");
  EXPECT_EQ(parts[1].name, "hall_2+closet");

  // a states bound: 2 objects, n * (n+1)^2 <= 50 allows n = 3 (48), not 4 (100)
  WorldModel two = w;
  two.objects.push_back(two.objects[0]);
  two.objects.back().name = "y";
  semap::world::ClusterOptions s;
  s.maxPlacements = 10;
  s.maxStates = 50;
  auto bounded = semap::world::partitionByClusters(two, s);
  EXPECT_FALSE(semap::world::checkPartitions(two, bounded));
  for (const auto& p : bounded) EXPECT_LE(semap::world::partitionStateCount(static_cast<int>(p.placements.size()), 2), 50);
  EXPECT_EQ(semap::world::partitionStateCount(3, 2), 48);
  EXPECT_EQ(bounded.size(), 3u);  // {a}, {b}, {c1} : 3 + 3 + 1, none can merge
}

TEST(Partitioners, MaxLinkDistanceKeepsFarClustersApart) {
  WorldModel w = load("examples/apartment/house.world");
  semap::world::ClusterOptions o;
  o.maxPlacements = 8;
  o.maxLinkDistance = 0.5;  // nothing is that close: every room stays alone... except none merge
  auto parts = semap::world::partitionByClusters(w, o);
  EXPECT_EQ(parts.size(), 4u);
  o.maxLinkDistance = 0;  // no limit: everything fits in 8, so one partition
  EXPECT_EQ(semap::world::partitionByClusters(w, o).size(), 1u);
}

TEST(Partitioners, CheckPartitionsFindsEveryViolation) {
  WorldModel w = load("examples/apartment/house.world");
  auto parts = semap::world::partitionByRooms(w);
  auto twice = parts;
  twice[0].placements.push_back(twice[1].placements[0]);
  EXPECT_NE(semap::world::checkPartitions(w, twice)->find("in two partitions"), std::string::npos);
  auto none = parts;
  none[1].placements.pop_back();
  EXPECT_NE(semap::world::checkPartitions(w, none)->find("'bookshelf' is in no partition"), std::string::npos);
  auto bad = parts;
  bad[0].placements.push_back(42);
  EXPECT_NE(semap::world::checkPartitions(w, bad)->find("does not exist"), std::string::npos);
  auto dup = parts;
  dup[1].name = dup[0].name;
  EXPECT_NE(semap::world::checkPartitions(w, dup)->find("two partitions are named"), std::string::npos);
}

// ---- through the plugins -------------------------------------------------

std::shared_ptr<semap::Partitioner> plugin(const std::string& name) {
  auto path = std::filesystem::path(SEMAP_PLUGIN_DIR) / ("libsemap-" + name + ".so");
  if (!std::filesystem::exists(path)) return nullptr;
  auto p = std::dynamic_pointer_cast<semap::Partitioner>(semap::loadPluginFile(path));
  if (p) p->configure(semap::ParamSet(p->parameters()));
  return p;
}

TEST(PartitionerPlugins, EachMatchesItsCriterion) {
  WorldModel w = load("examples/apartment/house.world");
  for (const std::string name : {"rooms", "whole", "cluster"}) {
    auto p = plugin(name);
    if (!p) GTEST_SKIP() << "plugin " << name << " not built";
    EXPECT_EQ(p->info().name, name);
    EXPECT_EQ(p->info().category, semap::Category::Partitioner);
    auto parts = p->partition(w);
    EXPECT_FALSE(semap::world::checkPartitions(w, parts)) << name;
    std::vector<Partition> direct = name == "rooms"   ? semap::world::partitionByRooms(w)
                                    : name == "whole" ? semap::world::partitionWhole(w)
                                                      : semap::world::partitionByClusters(w, {});
    ASSERT_EQ(parts.size(), direct.size()) << name;
    for (size_t i = 0; i < parts.size(); ++i) {
      EXPECT_EQ(parts[i].name, direct[i].name);
      EXPECT_EQ(parts[i].placements, direct[i].placements);
    }
  }
}

TEST(PartitionerPlugins, ClusterTakesItsParameters) {
  auto p = plugin("cluster");
  if (!p) GTEST_SKIP() << "plugin cluster not built";
  WorldModel w = load("examples/apartment/house.world");
  semap::ParamSet params(p->parameters());
  params.set("max_placements", int64_t{3});
  p->configure(params);
  EXPECT_EQ(p->partition(w).size(), 3u);
  params.set("max_states", int64_t{5});  // below 1 * 2^3 = 8 states of a single placement
  p->configure(params);
  EXPECT_THROW(p->partition(w), semap::Error);
}

// The partitions a run configuration's partitioner makes are held to the
// rule `semap check` applies to a world's own: a partition no object may be
// in cannot be compiled, and the message names where the partitioner was
// chosen. Unnamed, the world's own partitions apply.
TEST(PartitionerPlugins, ARunConfigPartitionWithNoObjectIsRefusedWhereItWasChosen) {
  if (!plugin("rooms")) GTEST_SKIP() << "plugin rooms not built";
  WorldModel w = fromText(
      "world flat\n"
      "room kitchen { placement table at (1, 1) }\n"
      "room lounge { placement sofa at (6, 2)  placement shelf at (8, 1) }\n"
      "door kitchen -- lounge at (4, 1.5)\n"
      "partition all { table, sofa, shelf }\n"
      "object keys kind keys volume 0.05 l only in lounge\n");
  const semap::RunConfig unnamed = semap::RunConfig::fromOverrides({});
  EXPECT_EQ(semap::compile::makePartitions(w, unnamed.partitioner).size(), 1u) << "the world's own";
  const semap::RunConfig named = semap::RunConfig::fromOverrides({"partitioner.name=rooms"});
  try {
    semap::compile::makePartitions(w, named.partitioner);
    ADD_FAILURE() << "accepted";
  } catch (const semap::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("--set partitioner.name=rooms"), std::string::npos) << msg;
    EXPECT_NE(msg.find("partitioning by 'rooms': no object may be in partition 'kitchen' ('table')"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("hint:"), std::string::npos) << msg;
  }
}

}  // namespace
