// Eqs. 8-10 and 13: the global belief, its projection onto a partition and
// the lift of a partition's posterior back, on the paper's apartment (the 8
// placements of Table 1) built in code.

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "semap/compile/compiler.hpp"
#include "semap/core/error.hpp"

namespace {

using namespace semap;
using compile::CompiledPartition;
using compile::GlobalBelief;

// kitchen: 0 kitchen_table, 1 kitchen_cabinet; living: 2 coffee_table,
// 3 sideboard, 4 bookshelf; dining: 5 dining_table; bedroom: 6 bed, 7 night_stand.
world::WorldModel apartment() {
  world::WorldModel w;
  for (const char* r : {"kitchen", "living_room", "dining_room", "bedroom"}) w.rooms.push_back({r, {}});
  const std::pair<const char*, int> placements[] = {{"kitchen_table", 0}, {"kitchen_cabinet", 0}, {"coffee_table", 1},
                                                    {"sideboard", 1},     {"bookshelf", 1},       {"dining_table", 2},
                                                    {"bed", 3},           {"night_stand", 3}};
  for (const auto& [name, room] : placements) {
    world::Placement p;
    p.name = name;
    p.room = room;
    w.placements.push_back(p);
  }
  for (const char* o : {"mug_gray", "cocacola", "pringles"}) {
    world::Object obj;
    obj.name = o;
    obj.placements = {0, 1, 2, 3, 4, 5, 6, 7};
    w.objects.push_back(obj);
  }
  return w;
}

// The living room's partition (waypoints 2, 3, 4) with every object.
CompiledPartition livingRoom(const world::WorldModel& w, bool gripper = false) {
  CompiledPartition c;
  c.partition.name = "living_room";
  c.partition.placements = {2, 3, 4};
  c.waypoints = {2, 3, 4};
  c.factorSizes = {3};
  for (int i = 0; i < static_cast<int>(w.objects.size()); ++i) {
    compile::ObjectProjection proj;
    proj.object = i;
    proj.localPlacements = {2, 3, 4};
    c.objects.push_back(proj);
    c.factorSizes.push_back(proj.numValues());
  }
  if (gripper) {
    c.hasGripper = true;
    c.factorSizes.push_back(2);
  }
  return c;
}

double total(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

double hellingerToOneHot(const std::vector<double>& p, size_t truth) {
  double s = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const double d = std::sqrt(p[i]) - (i == truth ? 1.0 : 0.0);
    s += d * d;
  }
  return std::sqrt(s) / std::sqrt(2.0);
}

TEST(GlobalBelief, InitialIsUniformOverEachObjectsPlacements) {
  const auto w = apartment();
  const auto b = GlobalBelief::initial(w);
  ASSERT_EQ(b.perObject.size(), 3u);
  for (const auto& p : b.perObject) {
    ASSERT_EQ(p.size(), 8u);
    for (double v : p) EXPECT_DOUBLE_EQ(v, 0.125);
    // the paper's starting Hellinger distance: sqrt(1 - 1/sqrt(8)) = 0.804
    EXPECT_NEAR(hellingerToOneHot(p, 3), std::sqrt(1 - 1 / std::sqrt(8.0)), 1e-12);
    EXPECT_NEAR(hellingerToOneHot(p, 3), 0.804, 1e-3);
  }
}

TEST(GlobalBelief, InitialUsesANormalisedPriorAndRejectsABadOne) {
  auto w = apartment();
  w.objects[1].placements = {0, 5};
  w.objects[1].prior = {3, 1};
  const auto b = GlobalBelief::initial(w);
  EXPECT_DOUBLE_EQ(b.perObject[1][0], 0.75);
  EXPECT_DOUBLE_EQ(b.perObject[1][1], 0.25);
  EXPECT_DOUBLE_EQ(b.probability(w, 1, 5), 0.25);
  EXPECT_DOUBLE_EQ(b.probability(w, 1, 3), 0.0) << "a placement outside the object's domain has probability 0";
  w.objects[1].prior = {1, 1, 1};
  EXPECT_THROW(GlobalBelief::initial(w), InputError);
  w.objects[1].prior = {};
  w.objects[1].placements = {};
  EXPECT_THROW(GlobalBelief::initial(w), InputError);
}

TEST(GlobalBelief, ProbabilityRejectsAnUnknownObject) {
  const auto w = apartment();
  const auto b = GlobalBelief::initial(w);
  EXPECT_THROW(b.probability(w, 3, 0), Error);
  EXPECT_THROW(b.probability(w, -1, 0), Error);
}

TEST(Decay, FollowsEquation10) {
  const auto w = apartment();
  auto b = GlobalBelief::initial(w);
  b.perObject[0] = {0.9, 0.1 / 7, 0.1 / 7, 0.1 / 7, 0.1 / 7, 0.1 / 7, 0.1 / 7, 0.1 / 7};
  auto before = b.perObject[0];
  compile::decay(b, 0.05, 0);
  for (size_t j = 0; j < 8; ++j) EXPECT_DOUBLE_EQ(b.perObject[0][j], before[j]) << "t = 0 leaves the belief";
  compile::decay(b, 0.05, 10);
  const double keep = std::exp(-0.5);
  for (size_t j = 0; j < 8; ++j) EXPECT_NEAR(b.perObject[0][j], 0.125 + (before[j] - 0.125) * keep, 1e-15);
  EXPECT_NEAR(total(b.perObject[0]), 1.0, 1e-12);
  // decaying in two halves equals decaying once (exponential semigroup)
  auto c = GlobalBelief::initial(w);
  c.perObject[0] = before;
  compile::decay(c, 0.05, 4);
  compile::decay(c, 0.05, 6);
  for (size_t j = 0; j < 8; ++j) EXPECT_NEAR(c.perObject[0][j], b.perObject[0][j], 1e-14);
  compile::decay(b, 0.05, 1e6);
  for (double v : b.perObject[0]) EXPECT_NEAR(v, 0.125, 1e-12) << "long decay reaches uniform";
  EXPECT_THROW(compile::decay(b, -1, 1), Error);
}

TEST(ObjectProjection, LocalOfMapsOutsidePlacementsToNone) {
  compile::ObjectProjection p;
  p.localPlacements = {2, 3, 4};
  EXPECT_EQ(p.noneValue(), 3);
  EXPECT_EQ(p.numValues(), 4);
  EXPECT_EQ(p.localOf(2), 0);
  EXPECT_EQ(p.localOf(4), 2);
  EXPECT_EQ(p.localOf(0), 3);
  EXPECT_EQ(p.localOf(7), 3);
}

TEST(CompiledPartition, StateEncodingIsMixedRadixFirstFactorMostSignificant) {
  const auto w = apartment();
  const auto c = livingRoom(w, true);  // sizes 3,4,4,4,2
  EXPECT_EQ(c.encodeState({0, 0, 0, 0, 1}), 1);
  EXPECT_EQ(c.encodeState({0, 0, 0, 1, 0}), 2);
  EXPECT_EQ(c.encodeState({1, 0, 0, 0, 0}), 4 * 4 * 4 * 2);
  EXPECT_EQ(c.encodeState({2, 3, 3, 3, 1}), 3 * 4 * 4 * 4 * 2 - 1);
  for (int s = 0; s < 3 * 4 * 4 * 4 * 2; ++s) EXPECT_EQ(c.encodeState(c.decodeState(s)), s);
  EXPECT_THROW(c.encodeState({3, 0, 0, 0, 0}), Error);
  EXPECT_THROW(c.encodeState({0, 0, 0}), Error);
  EXPECT_THROW(c.decodeState(3 * 4 * 4 * 4 * 2), Error);
  EXPECT_EQ(c.localWaypoint(3), 1);
  EXPECT_EQ(c.localWaypoint(0), -1);
}

TEST(CompiledPartition, ObservationBitKIsObjectFactorK) {
  const auto w = apartment();
  const auto c = livingRoom(w);
  const int o = c.encodeObservation({true, false, true});
  EXPECT_EQ(o, 5);
  EXPECT_TRUE(c.seen(o, 0));
  EXPECT_FALSE(c.seen(o, 1));
  EXPECT_TRUE(c.seen(o, 2));
  EXPECT_THROW(c.encodeObservation({true}), Error);
}

TEST(CompiledPartition, ProjectionFollowsEquation9) {
  const auto w = apartment();
  const auto c = livingRoom(w, true);
  auto b = GlobalBelief::initial(w);
  b.perObject[0] = {0.3, 0.1, 0.2, 0.05, 0.05, 0.1, 0.1, 0.1};  // inside: .2 .05 .05, none .7
  const auto flat = c.projectBelief(w, b, 1, true);
  ASSERT_EQ(flat.size(), 3 * 4 * 4 * 4 * 2);
  EXPECT_NEAR(flat.sum(), 1.0, 1e-12);
  const auto m0 = c.objectMarginal(flat, 0);
  EXPECT_NEAR(m0[0], 0.2, 1e-12);
  EXPECT_NEAR(m0[1], 0.05, 1e-12);
  EXPECT_NEAR(m0[2], 0.05, 1e-12);
  EXPECT_NEAR(m0[3], 0.7, 1e-12);
  const auto m1 = c.objectMarginal(flat, 1);
  EXPECT_NEAR(m1[3], 5.0 / 8.0, 1e-12);
  EXPECT_NEAR(m1[0], 1.0 / 8.0, 1e-12);
  // robot and gripper are known; the objects are independent (a product)
  for (int s = 0; s < flat.size(); ++s) {
    const auto v = c.decodeState(s);
    if (v[0] != 1 || v[4] != 1) {
      EXPECT_EQ(flat[s], 0.0);
      continue;
    }
    const double expected = m0[v[1]] * m1[v[2]] * c.objectMarginal(flat, 2)[v[3]];
    EXPECT_NEAR(flat[s], expected, 1e-12);
  }
  EXPECT_THROW(c.projectBelief(w, b, 3), Error);
}

TEST(CompiledPartition, LiftAfterProjectionIsTheIdentity) {
  const auto w = apartment();
  const auto c = livingRoom(w);
  auto b = GlobalBelief::initial(w);
  b.perObject[2] = {0.02, 0.08, 0.5, 0.1, 0.1, 0.1, 0.05, 0.05};
  const auto flat = c.projectBelief(w, b, 0);
  auto lifted = b;
  for (int k = 0; k < 3; ++k) c.liftMarginal(w, lifted, k, c.objectMarginal(flat, k));
  for (size_t i = 0; i < 3; ++i)
    for (size_t j = 0; j < 8; ++j) EXPECT_NEAR(lifted.perObject[i][j], b.perObject[i][j], 1e-12);
}

TEST(CompiledPartition, LiftFollowsEquation13) {
  const auto w = apartment();
  const auto c = livingRoom(w);
  auto b = GlobalBelief::initial(w);
  b.perObject[0] = {0.3, 0.1, 0.2, 0.05, 0.05, 0.1, 0.1, 0.1};  // outside mass 0.7
  c.liftMarginal(w, b, 0, {0.6, 0.1, 0.02, 0.28});
  const auto& p = b.perObject[0];
  EXPECT_NEAR(p[2], 0.6, 1e-12);
  EXPECT_NEAR(p[3], 0.1, 1e-12);
  EXPECT_NEAR(p[4], 0.02, 1e-12);
  // `none` = 0.28 shared by the outside placements in proportion to 0.3:0.1:0.1:0.1:0.1
  EXPECT_NEAR(p[0], 0.3 * 0.28 / 0.7, 1e-12);
  EXPECT_NEAR(p[1], 0.1 * 0.28 / 0.7, 1e-12);
  EXPECT_NEAR(p[7], 0.1 * 0.28 / 0.7, 1e-12);
  EXPECT_NEAR(total(p), 1.0, 1e-12);
  EXPECT_THROW(c.liftMarginal(w, b, 0, {0.5, 0.5}), Error);
  EXPECT_THROW(c.liftMarginal(w, b, 3, {0.25, 0.25, 0.25, 0.25}), Error);
}

TEST(CompiledPartition, LiftSharesNoneEvenlyWhenThePriorPutNothingOutside) {
  const auto w = apartment();
  const auto c = livingRoom(w);
  auto b = GlobalBelief::initial(w);
  b.perObject[1] = {0, 0, 0.5, 0.25, 0.25, 0, 0, 0};
  c.liftMarginal(w, b, 1, {0.25, 0.25, 0.1, 0.4});
  EXPECT_NEAR(b.perObject[1][0], 0.4 / 5, 1e-12);
  EXPECT_NEAR(b.perObject[1][5], 0.4 / 5, 1e-12);
  EXPECT_NEAR(total(b.perObject[1]), 1.0, 1e-12);
}

// Eq. 11 -> 13: when the likelihood of an observation is the same for every
// placement that `none` aggregates, Bayes' rule on the global variable equals
// Bayes' rule on the partition's variable lifted through Eq. 13.
TEST(CompiledPartition, LiftOfTheLocalPosteriorEqualsTheGlobalPosterior) {
  const auto w = apartment();
  const auto c = livingRoom(w);
  auto b = GlobalBelief::initial(w);
  b.perObject[0] = {0.3, 0.1, 0.2, 0.05, 0.05, 0.1, 0.1, 0.1};
  // p(yes | object at local value): robot at the sideboard sees it well there,
  // a little at its neighbours, and 0.05 (false positives) anywhere outside.
  const std::vector<double> yesLocal = {0.3, 0.85, 0.25, 0.05};
  for (bool seen : {true, false}) {
    auto global = b.perObject[0];
    for (size_t j = 0; j < 8; ++j) {
      const int v = c.objects[0].localOf(w.objects[0].placements[j]);
      global[j] *= seen ? yesLocal[v] : 1 - yesLocal[v];
    }
    const double z = total(global);
    for (double& v : global) v /= z;

    const auto flat = c.projectBelief(w, b, 1);
    auto local = c.objectMarginal(flat, 0);
    for (size_t v = 0; v < local.size(); ++v) local[v] *= seen ? yesLocal[v] : 1 - yesLocal[v];
    const double zl = total(local);
    for (double& v : local) v /= zl;
    auto lifted = b;
    c.liftMarginal(w, lifted, 0, local);
    for (size_t j = 0; j < 8; ++j) EXPECT_NEAR(lifted.perObject[0][j], global[j], 1e-12) << "seen=" << seen;
  }
}

TEST(CompiledPartition, ObjectWithARestrictedDomain) {
  auto w = apartment();
  w.objects[2].placements = {0, 2, 5};  // only kitchen table, coffee table, dining table
  auto c = livingRoom(w);
  auto b = GlobalBelief::initial(w);
  const auto flat = c.projectBelief(w, b, 2);
  const auto m = c.objectMarginal(flat, 2);
  EXPECT_NEAR(m[0], 1.0 / 3, 1e-12);
  EXPECT_NEAR(m[1], 0.0, 1e-12) << "the sideboard is not in pringles' domain";
  EXPECT_NEAR(m[3], 2.0 / 3, 1e-12);
  c.liftMarginal(w, b, 2, {0.9, 0, 0, 0.1});
  EXPECT_NEAR(b.perObject[2][1], 0.9, 1e-12);
  EXPECT_NEAR(b.perObject[2][0], 0.05, 1e-12);
  EXPECT_NEAR(b.perObject[2][2], 0.05, 1e-12);
}

}  // namespace
