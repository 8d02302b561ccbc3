// Unit tests of SARSOP's parts: the fast informed bound, the sawtooth upper
// bound, the alpha-vector store and its caches, the belief tree.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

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

namespace {
// A random belief over `states` states whose support is a random subset of
// about `fill` of them; masses spread over many orders of magnitude (with a
// few near the subnormal range) as after long observation sequences.
SparseBelief randomBelief(std::mt19937_64& rng, int states, double fill) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  pomdp::Vector v = pomdp::Vector::Zero(states);
  for (int s = 0; s < states; ++s) {
    if (u(rng) >= fill) continue;
    const double x = u(rng);
    v[s] = x < 0.05 ? 1e-300 * (1 + x) : std::pow(10.0, -12.0 * u(rng)) * (0.5 + x);
  }
  if (v.sum() == 0) v[static_cast<Eigen::Index>(rng() % static_cast<uint64_t>(states))] = 1;
  return SparseBelief(v / v.sum());
}

// alpha_j . b as the store defines it: over the support in order, four states
// at a time, (((0 + g_0) + g_1) + ...), g = m0 a(s0) + m1 a(s1) + m2 a(s2) + m3 a(s3)
double storeDot(const LowerBound& lb, uint32_t j, const SparseBelief& b) {
  double v = 0;
  size_t k = 0;
  const size_t n = b.size();
  for (; k + 4 <= n; k += 4)
    v += b.mass[k] * lb.at(b.index[k], j) + b.mass[k + 1] * lb.at(b.index[k + 1], j) +
         b.mass[k + 2] * lb.at(b.index[k + 2], j) + b.mass[k + 3] * lb.at(b.index[k + 3], j);
  for (; k < n; ++k) v += b.mass[k] * lb.at(b.index[k], j);
  return v;
}
}  // namespace

TEST(SarsopLowerBound, BatchedAndSingleEvaluationsAgreeToTheBitWithAPlainScan) {
  // 2 500 vectors: past one column block of the batched scan (1 024), and not
  // a multiple of its eight-vector tiles; beliefs that have seen different
  // prefixes of the store, as a batch of tree nodes has
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, 3.0);
  const int S = 61;
  LowerBound lb(S);
  std::vector<SparseBelief> beliefs;
  for (int i = 0; i < 40; ++i) beliefs.push_back(randomBelief(rng, S, i % 3 == 0 ? 1.0 : 0.3));
  std::vector<LowerCache> single(beliefs.size()), batched(beliefs.size());
  std::vector<const SparseBelief*> bp;
  std::vector<LowerCache*> cp;
  for (size_t i = 0; i < beliefs.size(); ++i) {
    bp.push_back(&beliefs[i]);
    cp.push_back(&batched[i]);
  }
  pomdp::Vector alpha(S);
  for (int j = 0; j < 2500; ++j) {
    for (int s = 0; s < S; ++s) alpha[s] = gauss(rng);
    lb.add(alpha, j % 4, {}, -1);
    // some beliefs catch up along the way, in both forms
    if (j % 700 == 13) {
      for (size_t i = 0; i < beliefs.size(); i += 3) lb.evaluate(beliefs[i], single[i]);
      for (size_t i = 0; i < beliefs.size(); i += 3) lb.evaluate(&bp[i], &cp[i], 1);
    }
  }
  lb.evaluate(bp.data(), cp.data(), bp.size());
  for (size_t i = 0; i < beliefs.size(); ++i) {
    const double v = lb.evaluate(beliefs[i], single[i]);
    double expected = -std::numeric_limits<double>::infinity();
    uint32_t best = 0;
    for (uint32_t j = 0; j < lb.size(); ++j) {
      const double x = storeDot(lb, j, beliefs[i]);
      if (x > expected) {
        expected = x;
        best = j;
      }
    }
    EXPECT_EQ(v, expected) << "belief " << i;
    EXPECT_EQ(single[i].best, best) << "belief " << i;
    EXPECT_EQ(batched[i].value, expected) << "belief " << i;
    EXPECT_EQ(batched[i].best, best) << "belief " << i;
    EXPECT_EQ(batched[i].checked, lb.size());
    EXPECT_NEAR(lb.dot(best, beliefs[i]), expected, 1e-9);  // and it is the dot product
  }
}

TEST(SarsopUpperBound, SawtoothEqualsAPlainMinimumOverAllPointsToTheBit) {
  // The evaluation rejects most points by a multiplication test and reads
  // only the points whose support starts inside the belief's; its value must
  // still be exactly min(corner, min_i corner + phi_i excess_i) with phi_i the
  // rounded quotients' minimum, including for points equal to the belief
  // (phi = 1, ties at the threshold) and masses near the subnormal range.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int S = 24;
  pomdp::Vector corners(S);
  for (int s = 0; s < S; ++s) corners[s] = 5 + 10 * u(rng);
  UpperBound ub(corners);
  std::vector<SparseBelief> pointBeliefs;
  std::vector<double> excess;
  std::vector<SparseBelief> probes;
  for (int i = 0; i < 30; ++i) probes.push_back(randomBelief(rng, S, i % 2 ? 1.0 : 0.5));
  for (int i = 0; i < 3000; ++i) {
    // a third of the points are probes themselves or mixtures close to them
    SparseBelief b = randomBelief(rng, S, 0.15 + 0.85 * u(rng));
    if (i % 3 == 0) b = probes[static_cast<size_t>(i) % probes.size()];
    const double value = b.dot(corners) - (0.1 + 4 * u(rng));
    // and every fifth comes back with a value a hair lower, so that the
    // later copy wins by a few ulps of the threshold the fast test uses
    for (int copy = 0; copy < (i % 5 == 0 ? 4 : 1); ++copy) {
      const double v = value - copy * 3e-14 * std::abs(value);
      if (ub.add(b, v) < 0) continue;
      pointBeliefs.push_back(b);
      excess.push_back(v - b.dot(corners));
    }
  }
  ASSERT_GT(pointBeliefs.size(), 2500u);
  for (size_t t = 0; t < probes.size(); ++t) {
    const SparseBelief& b = probes[t];
    const pomdp::Vector dense = b.dense(S);
    const double corner = b.dot(corners);
    double expected = corner;
    for (size_t i = 0; i < pointBeliefs.size(); ++i) {
      double phi = 1.0;
      for (size_t k = 0; k < pointBeliefs[i].size(); ++k)
        phi = std::min(phi, dense[pointBeliefs[i].index[k]] / pointBeliefs[i].mass[k]);
      if (phi > 0) expected = std::min(expected, corner + phi * excess[i]);
    }
    UpperCache cache;
    EXPECT_EQ(ub.evaluate(b, cache), expected) << "probe " << t;
    EXPECT_LT(expected, corner) << "probe " << t;  // the probe's own points lower it
  }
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
