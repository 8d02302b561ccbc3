// Unit tests of SARSOP's parts: the fast informed bound, the sawtooth upper
// bound, the alpha-vector store and its caches, the belief tree.

#include <gtest/gtest.h>

#include "belief_tree.hpp"
#include "lower_bound.hpp"
#include "sarsop_engine.hpp"
#include "sarsop_models.hpp"
#include "upper_bound.hpp"

using namespace semap;
using namespace semap::sarsop;

namespace {
SparseBelief belief(std::initializer_list<double> masses) {
  pomdp::Vector v(static_cast<Eigen::Index>(masses.size()));
  Eigen::Index i = 0;
  for (double m : masses) v[i++] = m;
  return SparseBelief(v);
}
}  // namespace

TEST(SarsopFib, TigerCornersAreUpperBoundsBelowTheMdp) {
  const pomdp::Model m = testmodels::tiger();
  pomdp::BackupContext context(m);
  FibReport report;
  const Eigen::MatrixXd Q = fastInformedBound(context, 1e-9, 1e9, &report);
  EXPECT_TRUE(report.complete);
  EXPECT_LT(report.residual, 1e-9);
  // the MDP value of tiger: open the right door every step, 10 / (1 - 0.95) = 200
  const pomdp::Vector corners = Q.rowwise().maxCoeff();
  EXPECT_LE(corners[0], 200.0 + 1e-6);
  // the optimal value at a corner: knowing the tiger is left, the best plan
  // opens right at once and then faces a fresh tiger (value 19.37 at uniform):
  // 10 + 0.95 * 19.3714 = 28.40 <= V*(corner) <= FIB
  EXPECT_GE(corners[0], 10 + 0.95 * 19.3713);
  EXPECT_GE(corners[1], 10 + 0.95 * 19.3713);
  // listening forever is worth -20 everywhere: far below
  EXPECT_GT(corners.minCoeff(), -20.0);
}

TEST(SarsopFib, InformationRewardsRaiseTheCornersByTheBestCommit) {
  pomdp::Model m = testmodels::irRoom();
  pomdp::BackupContext withIr(m);
  const Eigen::MatrixXd Qir = fastInformedBound(withIr, 1e-9, 1e9);
  pomdp::Model plain = m;
  plain.informationRewards.clear();
  pomdp::BackupContext without(plain);
  const Eigen::MatrixXd Q = fastInformedBound(without, 1e-9, 1e9);
  // the true object value is committed to every step: R_c = 1 per factor per step
  for (int s = 0; s < m.numStates(); ++s) EXPECT_NEAR(Qir.row(s).maxCoeff() - Q.row(s).maxCoeff(), 2.0 / 0.05, 1e-5);
}

TEST(SarsopUpperBound, SawtoothInterpolatesPointsAndCorners) {
  UpperBound ub(pomdp::Vector::Constant(2, 10.0));
  const SparseBelief mid = belief({0.5, 0.5});
  UpperCache c0;
  EXPECT_DOUBLE_EQ(ub.evaluate(mid, c0), 10.0);
  EXPECT_EQ(ub.add(mid, 12.0), -1);  // above the corner interpolation: no information
  const int64_t p = ub.add(mid, 4.0);
  ASSERT_GE(p, 0);
  EXPECT_DOUBLE_EQ(ub.evaluate(mid, c0), 4.0);  // the cache picks up the new point
  UpperCache c1;
  // b = (0.75, 0.25): phi = min(0.75/0.5, 0.25/0.5) = 0.5, so 10 + 0.5 (4 - 10) = 7
  EXPECT_NEAR(ub.evaluate(belief({0.75, 0.25}), c1), 7.0, 1e-12);
  UpperCache c2;
  EXPECT_DOUBLE_EQ(ub.evaluate(belief({1.0, 0.0}), c2), 10.0);  // a corner keeps its value
  // a killed point is skipped by fresh caches but never raises a cached value
  ub.kill(p);
  UpperCache c3;
  EXPECT_DOUBLE_EQ(ub.evaluate(mid, c3), 10.0);
  EXPECT_DOUBLE_EQ(ub.evaluate(mid, c0), 4.0);
}

TEST(SarsopUpperBound, CompactionKeepsValues) {
  UpperBound ub(pomdp::Vector::Constant(3, 5.0));
  std::vector<int64_t> ids;
  for (int k = 0; k < 200; ++k) {
    const double x = 0.2 + 0.003 * k;
    ids.push_back(ub.add(belief({x, 1 - x - 0.1, 0.1}), 4.0 - 0.001 * k));
  }
  for (size_t k = 0; k < ids.size(); k += 2) ub.kill(ids[k]);
  const SparseBelief probe = belief({0.4, 0.4, 0.2});
  UpperCache before;
  const double v = ub.evaluate(probe, before);
  ASSERT_TRUE(ub.wantsCompaction() || ub.liveSize() == 100);
  std::vector<uint32_t> keptBefore;
  ub.compact(keptBefore);
  EXPECT_EQ(ub.size(), 100u);
  UpperCache after;
  EXPECT_DOUBLE_EQ(ub.evaluate(probe, after), v);
  remapUpperCache(before, keptBefore);
  EXPECT_EQ(before.checked, 100u);
}

TEST(SarsopLowerBound, IncrementalCacheMatchesFullScanAndCompaction) {
  LowerBound lb(3);
  const SparseBelief b = belief({0.2, 0.3, 0.5});
  LowerCache cache;
  lb.add(pomdp::Vector::Constant(3, 1.0), 0, {}, -1);
  EXPECT_DOUBLE_EQ(lb.evaluate(b, cache), 1.0);
  pomdp::Vector v(3);
  v << 0, 0, 3;  // 1.5 at b
  const uint32_t j = lb.add(v, 1, {}, -1);
  v << 5, 0, 0;  // 1.0 at b
  lb.add(v, 2, {}, -1);
  EXPECT_DOUBLE_EQ(lb.evaluate(b, cache), 1.5);
  EXPECT_EQ(cache.best, j);
  EXPECT_EQ(cache.checked, 3u);
  // dropping vector 0 moves the best from index 1 to 0
  const std::vector<char> keep = {0, 1, 1};
  const std::vector<uint32_t> keptBefore = {0, 0, 1, 2};
  const auto map = lb.compact(keep);
  remapLowerCache(cache, map, keptBefore);
  EXPECT_EQ(cache.best, 0u);
  EXPECT_EQ(cache.checked, 2u);
  EXPECT_EQ(lb.action(0), 1);
  LowerCache fresh;
  EXPECT_DOUBLE_EQ(lb.evaluate(b, fresh), 1.5);
}

TEST(SarsopTree, IdenticalBeliefsShareANode) {
  const pomdp::Model m = testmodels::tiger();
  pomdp::BackupContext context(m);
  BeliefTree tree(m.numActions());
  bool created = false;
  const int root = tree.findOrAdd(belief({0.5, 0.5}), created);
  EXPECT_TRUE(created);
  const std::vector<int> fresh = tree.expand(root, context, false);
  // listen gives two new beliefs (0.85/0.15 and 0.15/0.85); opening a door
  // resets to the uniform belief: the root itself
  EXPECT_EQ(fresh.size(), 2u);
  const ActionBranch& open = tree.branch(root, 1);
  ASSERT_EQ(open.edgeEnd - open.edgeBegin, 2u);
  for (const ObservationEdge* e = tree.edgesBegin(open); e != tree.edgesEnd(open); ++e) {
    EXPECT_EQ(e->child, root);
    EXPECT_DOUBLE_EQ(e->probability, 0.5);
  }
  EXPECT_DOUBLE_EQ(tree.branch(root, 0).reward, -1.0);
  EXPECT_DOUBLE_EQ(tree.branch(root, 2).reward, -45.0);
  tree.findOrAdd(belief({0.5 + 1e-12, 0.5 - 1e-12}), created);
  EXPECT_FALSE(created);
}

TEST(SarsopEngineParts, BoundsHoldEverywhereOnARandomModel) {
  const pomdp::Model m = testmodels::randomModel(7, 12, 3, 3, 3);
  SarsopEngine engine(m, SarsopOptions{});
  pomdp::Termination t;
  t.maxIterations = 200;
  const SolveResult r = engine.solve(m.initialBelief, t);
  ASSERT_TRUE(r.upperBound.has_value());
  EXPECT_LE(r.lowerBound, *r.upperBound + 1e-9);
  // the lower bound is the value of the returned vectors at b0
  EXPECT_NEAR(r.policy.value(m.initialBelief), r.lowerBound, 1e-9);
  // at every belief of the tree the lower bound stays below the upper one
  for (size_t i = 0; i < engine.tree().size(); ++i) {
    const SparseBelief& b = engine.tree().node(static_cast<int>(i)).belief;
    EXPECT_LE(engine.lowerAt(b), engine.upperAt(b) + 1e-7) << "node " << i;
  }
}
