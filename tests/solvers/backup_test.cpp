// Tests of the shared point-based machinery (semap/pomdp/backup.hpp).

#include "semap/pomdp/backup.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "test_models.hpp"

namespace semap::pomdp {
namespace {

using semap::testing::roomModel;
using semap::testing::tigerModel;

SparseBelief tigerBelief(double left) { return SparseBelief(Eigen::Vector2d(left, 1.0 - left)); }

// Point-based value iteration over a fixed belief set, `sweeps` times.
std::vector<AlphaVector> sweepBackups(const BackupContext& ctx, const std::vector<SparseBelief>& B,
                                      std::vector<AlphaVector> gamma, int sweeps) {
  for (int k = 0; k < sweeps; ++k) {
    AlphaMatrix gm(gamma);
    gamma = backupAll(ctx, gm, B);
    removeDuplicateVectors(gamma);
  }
  return gamma;
}

TEST(BackupContext, ProjectionsSumToTransitionRows) {
  const Model m = roomModel(2, 2);
  const BackupContext ctx(m);
  for (int a = 0; a < ctx.numActions(); ++a) {
    Vector rowSums = Vector::Zero(ctx.numStates());
    for (int o : ctx.possibleObservations(a)) rowSums += ctx.projection(a, o) * Vector::Ones(ctx.numStates());
    for (int s = 0; s < ctx.numStates(); ++s) EXPECT_NEAR(rowSums[s], 1.0, 1e-12) << "action " << a << " state " << s;
  }
  // moving observes only observation 0; looking can give all of them
  EXPECT_EQ(ctx.possibleObservations(0), std::vector<int>{0});
  EXPECT_EQ(ctx.possibleObservations(2).size(), 4u);
}

TEST(BackupContext, RejectsInconsistentSizes) {
  Model m = tigerModel();
  m.reward.resize(2, 2);
  EXPECT_THROW(BackupContext{m}, ModelError);
}

TEST(Successors, TigerListenIsBayes) {
  const Model m = tigerModel();
  const BackupContext ctx(m);
  const auto next = successors(ctx, tigerBelief(0.5), 0);
  ASSERT_EQ(next.size(), 2u);
  EXPECT_NEAR(next[0].probability + next[1].probability, 1.0, 1e-12);
  EXPECT_NEAR(next[0].probability, 0.5, 1e-12);
  // hearing the tiger on the left: b(left) = 0.85
  EXPECT_NEAR(next[0].belief.dense(2)[0], 0.85, 1e-12);
  SparseBelief out;
  const double p = updateBelief(ctx, tigerBelief(0.85), 0, 0, out);
  EXPECT_NEAR(p, 0.85 * 0.85 + 0.15 * 0.15, 1e-12);
  EXPECT_NEAR(out.dense(2)[0], 0.85 * 0.85 / p, 1e-12);
  EXPECT_NEAR(observationProbability(ctx, tigerBelief(0.85), 0, 0), p, 1e-12);
}

TEST(Successors, ImpossibleObservationGivesZero) {
  const Model m = roomModel(2, 1);
  const BackupContext ctx(m);
  SparseBelief b0(m.initialBelief), out;
  EXPECT_EQ(updateBelief(ctx, b0, 0, 1, out), 0.0);  // moving never says "yes"
  EXPECT_EQ(out.size(), 0u);
}

TEST(InitialBounds, BlindAndMinReward) {
  const Model m = tigerModel();
  const BackupContext ctx(m);
  const auto blind = blindPolicyVectors(ctx);
  ASSERT_EQ(blind.size(), 3u);
  // listening forever: -1 / (1 - 0.95) = -20 in both states
  EXPECT_NEAR(blind[0].values[0], -20.0, 1e-6);
  EXPECT_NEAR(blind[0].values[1], -20.0, 1e-6);
  // opening left forever: the state is uniform after the first step
  const double later = 0.95 * (0.5 * -100 + 0.5 * 10) / 0.05;
  EXPECT_NEAR(blind[1].values[0], -100 + later, 1e-6);
  EXPECT_NEAR(blind[1].values[1], 10 + later, 1e-6);
  const AlphaVector v0 = minRewardVector(ctx);
  EXPECT_NEAR(v0.values[0], -2000.0, 1e-9);
  EXPECT_EQ(v0.action, 0);  // listen has the best worst case
  // from the model alone: the same vector
  const AlphaVector fromModel = minRewardVector(m);
  EXPECT_EQ(fromModel.values, v0.values);
  EXPECT_EQ(fromModel.action, v0.action);
}

TEST(InitialBounds, BlindVectorsStoppedEarlyAreStillLowerBounds) {
  const Model m = tigerModel();
  const BackupContext ctx(m);
  const auto full = blindPolicyVectors(ctx);
  for (int iterations : {0, 1, 5}) {
    int asked = 0;
    const auto early = blindPolicyVectors(ctx, 1e-8, 100000, [&] { return asked++ >= iterations; });
    ASSERT_EQ(early.size(), full.size());
    for (size_t k = 0; k < full.size(); ++k) {
      EXPECT_EQ(early[k].action, full[k].action);
      EXPECT_TRUE((early[k].values.array() <= full[k].values.array() + 1e-9).all()) << iterations;
      EXPECT_TRUE((early[k].values.array() >= -2000.0 - 1e-9).all()) << iterations;
    }
    if (iterations == 0) {
      EXPECT_NEAR(early[1].values[0], -2000.0, 1e-9);  // min R(., open-left) / (1 - gamma)
    }
  }
}

TEST(BackupContext, StopsWhileBuildingWhenAsked) {
  const Model m = semap::testing::largeIdleModel(20000);
  int asked = 0;
  EXPECT_THROW(BackupContext(m, [&] { return ++asked > 3; }), Interrupted);
  EXPECT_EQ(asked, 4);  // asked before the first action and every 4096 states, then stopped at once
  const BackupContext whole(m, [] { return false; });
  EXPECT_EQ(whole.possibleObservations(0).size(), 2u);
  EXPECT_NEAR(whole.projection(0, 1).coeff(7, 7), 0.5, 1e-12);
}

TEST(Backup, TigerPointBasedValueIterationReachesOptimum) {
  const Model m = tigerModel();
  const BackupContext ctx(m);
  std::vector<SparseBelief> B;
  for (int i = 0; i <= 40; ++i) B.push_back(tigerBelief(i / 40.0));
  const auto gamma = sweepBackups(ctx, B, {minRewardVector(ctx)}, 400);
  const double v = valueAt(gamma, m.initialBelief);
  EXPECT_NEAR(v, 19.37, 0.005 * 19.37);
  // at b0 the best action is to listen
  EXPECT_EQ(gamma[bestVector(gamma, SparseBelief(m.initialBelief))].action, 0);
}

TEST(Backup, VectorAndMatrixFormsAgree) {
  const Model m = roomModel(2, 2);
  const BackupContext ctx(m);
  Rng rng(7);
  const auto B = exploreBeliefs(ctx, SparseBelief(m.initialBelief), 60, 20, rng);
  const auto gamma = sweepBackups(ctx, B, blindPolicyVectors(ctx), 5);
  const AlphaMatrix gm(gamma);
  for (const auto& b : B) {
    double v1 = 0, v2 = 0;
    const AlphaVector a1 = backup(ctx, gamma, b.dense(ctx.numStates()), &v1);
    const AlphaVector a2 = backup(ctx, gm, b, &v2);
    EXPECT_NEAR(v1, v2, 1e-9);
    EXPECT_EQ(a1.action, a2.action);
    EXPECT_EQ(a1.irChoices, a2.irChoices);
    EXPECT_LT((a1.values - a2.values).cwiseAbs().maxCoeff(), 1e-9);
    // the reported value is the vector's value at b
    EXPECT_NEAR(b.dot(a2.values), v2, 1e-9);
  }
}

TEST(Backup, IrChoicesFollowBeta) {
  // one object, two waypoints: commit exactly when the belief exceeds beta = 0.9
  const Model m = roomModel(2, 1);
  const BackupContext ctx(m);
  std::vector<int> choices;
  Vector b = Vector::Zero(ctx.numStates());
  b[0] = 0.95;  // robot at w0, object at w0
  b[1] = 0.05;  // object at w1
  EXPECT_NEAR(bestInformationChoices(ctx, SparseBelief(b), choices), 0.95 * 1 - 0.05 * 9, 1e-12);
  EXPECT_EQ(choices, std::vector<int>{0});
  b[0] = 0.85;
  b[1] = 0.15;
  EXPECT_EQ(bestInformationChoices(ctx, SparseBelief(b), choices), 0.0);
  EXPECT_EQ(choices, std::vector<int>{-1});
}

TEST(Backup, FactoredIrEqualsFlattenedJointModel) {
  // Against the same value function, the factored backup and the backup of the
  // flattened joint-action model give the same value at every belief (their
  // vectors may differ where actions tie). Gamma evolves by factored sweeps.
  const Model factored = roomModel(2, 2);
  const Model flat = flattenInformationRewards(factored);
  ASSERT_EQ(flat.numActions(), factored.numActions() * 4 * 4);
  ASSERT_FALSE(flat.hasInformationRewards());
  const BackupContext fctx(factored), jctx(flat);
  Rng rng(11);
  const auto B = exploreBeliefs(fctx, SparseBelief(factored.initialBelief), 120, 30, rng);
  std::vector<AlphaVector> gamma = {minRewardVector(fctx)};
  for (int sweep = 0; sweep < 30; ++sweep) {
    const AlphaMatrix gm(gamma);
    for (const auto& b : B) {
      double vf = 0, vj = 0;
      const AlphaVector af = backup(fctx, gm, b, &vf);
      const AlphaVector aj = backup(jctx, gm, b, &vj);
      ASSERT_NEAR(vf, vj, 1e-9) << "sweep " << sweep;
      ASSERT_NEAR(b.dot(af.values), b.dot(aj.values), 1e-9) << "sweep " << sweep;
      ASSERT_EQ(af.irChoices.size(), 2u);
      EXPECT_TRUE(aj.irChoices.empty());
    }
    gamma = sweepBackups(fctx, B, gamma, 1);
  }
  EXPECT_GT(valueAt(gamma, factored.initialBelief), -2.0);
}

// A support budget cuts the exploration short but keeps what it has: the
// first beliefs of the unlimited run, in order, and at least minCount of them.
TEST(Backup, ExplorationUnderASupportBudgetIsAPrefixOfTheUnlimitedOne) {
  const Model m = roomModel(3, 2);
  const BackupContext ctx(m);
  const SparseBelief b0(m.initialBelief);
  Rng a(21), b(21), c(21);
  const auto all = exploreBeliefs(ctx, b0, 300, 30, a);
  bool limited = true;
  const auto same = exploreBeliefs(ctx, b0, 300, 30, c, {}, std::numeric_limits<size_t>::max(), 0, &limited);
  EXPECT_FALSE(limited);
  EXPECT_EQ(same.size(), all.size());
  size_t total = 0;
  for (size_t k = 0; k < 100; ++k) total += all[k].size();
  const auto cut = exploreBeliefs(ctx, b0, 300, 30, b, {}, total, 40, &limited);
  EXPECT_TRUE(limited);
  ASSERT_EQ(cut.size(), 100u);  // the 101st would pass the budget
  for (size_t k = 0; k < cut.size(); ++k) EXPECT_EQ(l1Distance(cut[k], all[k]), 0.0) << k;
  Rng d(21);
  const auto least = exploreBeliefs(ctx, b0, 300, 30, d, {}, 1, 40, &limited);  // a budget below one belief
  EXPECT_TRUE(limited);
  EXPECT_EQ(least.size(), 40u);
}

TEST(Backup, SerialEqualsParallel) {
  const Model m = roomModel(2, 2);
  const BackupContext ctx(m);
  Rng rng(3);
  const auto B = exploreBeliefs(ctx, SparseBelief(m.initialBelief), 200, 30, rng);
  const AlphaMatrix gm(sweepBackups(ctx, B, blindPolicyVectors(ctx), 3));
  const int before = parallel::threads();
  parallel::setThreads(1);
  std::vector<double> v1;
  const auto serial = backupAll(ctx, gm, B, &v1);
  parallel::setThreads(2);
  std::vector<double> v2;
  const auto par = backupAll(ctx, gm, B, &v2);
  parallel::setThreads(before);
  ASSERT_EQ(serial.size(), par.size());
  for (size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(v1[i], v2[i]);
    EXPECT_EQ(serial[i].action, par[i].action);
    EXPECT_TRUE(serial[i].values == par[i].values);
  }
}

TEST(Pruning, PointwiseDominatedAndDuplicates) {
  std::vector<AlphaVector> g(4);
  g[0].values = Eigen::Vector2d(1, 0);
  g[1].values = Eigen::Vector2d(0, 1);
  g[2].values = Eigen::Vector2d(0.5, -1);  // dominated by g[0]
  g[3].values = Eigen::Vector2d(1, 0);     // equal to g[0]
  g[3].action = 1;
  prunePointwiseDominated(g);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].values, Eigen::Vector2d(1, 0));
  EXPECT_EQ(g[0].action, 0);
  std::vector<AlphaVector> d(3);
  d[0].values = Eigen::Vector2d(1, 2);
  d[1].values = Eigen::Vector2d(1, 2);
  d[2].values = Eigen::Vector2d(1, 2);
  d[2].action = 2;
  removeDuplicateVectors(d);
  EXPECT_EQ(d.size(), 2u);
}

TEST(Exploration, DistinctBeliefsFromB0) {
  const Model m = tigerModel();
  const BackupContext ctx(m);
  Rng rng(5);
  const auto B = exploreBeliefs(ctx, SparseBelief(m.initialBelief), 30, 10, rng);
  ASSERT_FALSE(B.empty());
  EXPECT_NEAR(B[0].dense(2)[0], 0.5, 1e-12);
  for (size_t i = 0; i < B.size(); ++i)
    for (size_t j = i + 1; j < B.size(); ++j) EXPECT_GT(l1Distance(B[i], B[j]), 1e-9);
  Rng again(5);
  const auto B2 = exploreBeliefs(ctx, SparseBelief(m.initialBelief), 30, 10, again);
  ASSERT_EQ(B.size(), B2.size());
  for (size_t i = 0; i < B.size(); ++i) EXPECT_EQ(l1Distance(B[i], B2[i]), 0.0);
}

// The packed argmax against plain in-order sums, to the bit: Gamma sizes
// around the 16-column tiles, ties resolved to the lowest index, within a
// tile and across tiles.
TEST(AlphaMatrix, ArgmaxIsTheInOrderSumToTheBit) {
  Rng rng(11);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  const int S = 23;
  for (size_t count : {1u, 2u, 15u, 16u, 17u, 33u, 70u, 161u}) {
    std::vector<AlphaVector> gamma(count);
    for (size_t j = 0; j < count; ++j) {
      gamma[j].values = Vector(S);
      for (int s = 0; s < S; ++s) gamma[j].values[s] = u(rng);
    }
    if (count > 20) gamma[19].values = gamma[3].values;  // a tie: index 3 must win where they are best
    // and ties many tiles apart (tiles with nothing above the best are skipped)
    if (count > 150) {
      gamma[150].values = gamma[3].values;
      gamma[140].values = gamma[100].values;
    }
    AlphaMatrix packed(gamma);
    AlphaMatrix appended;
    for (const auto& alpha : gamma) appended.append(alpha.values);
    ASSERT_EQ(appended.size(), count);
    for (int trial = 0; trial < 50; ++trial) {
      SparseBelief b;
      for (int s = 0; s < S; ++s)
        if (u(rng) > 0) {
          b.index.push_back(s);
          b.mass.push_back(u(rng) + 5.0);
        }
      if (b.size() == 0) continue;
      size_t want = 0;
      double wantValue = 0;
      for (size_t j = 0; j < count; ++j) {
        double v = 0;
        for (size_t k = 0; k < b.size(); ++k) v += b.mass[k] * gamma[j].values[b.index[k]];
        if (j == 0 || v > wantValue) {
          wantValue = v;
          want = j;
        }
      }
      for (const AlphaMatrix* m : {&packed, &appended}) {
        double got = 0;
        EXPECT_EQ(m->argmax(b, &got), want);
        EXPECT_EQ(got, wantValue);
      }
    }
  }
}

TEST(AlphaMatrix, AppendAfterAssign) {
  const Model m = tigerModel();
  const BackupContext ctx(m);
  std::vector<AlphaVector> gamma = blindPolicyVectors(ctx);
  AlphaMatrix gm(gamma);
  gamma.push_back(minRewardVector(ctx));
  gm.append(gamma.back().values);
  const AlphaMatrix fresh(gamma);
  ASSERT_EQ(gm.size(), fresh.size());
  for (size_t j = 0; j < gm.size(); ++j)
    for (int s = 0; s < 2; ++s) EXPECT_EQ(gm.at(s, j), fresh.at(s, j));
  EXPECT_THROW(gm.append(Vector::Zero(3)), Error);  // a misuse, not a ModelError (a plugin's bug)
  try {
    gm.append(Vector::Zero(3));
  } catch (const ModelError&) {
    ADD_FAILURE() << "a misuse must not be a ModelError";
  } catch (const Error&) {
  }
}

// Greedy runs backed up leaf to root: values only rise (on any belief), the
// vectors stay in step with their matrix, and on Tiger the repeated passes
// alone reach the optimum.
TEST(Backup, GreedyTrajectoryBackupsNeverLowerAValue) {
  const Model m = tigerModel();
  const BackupContext ctx(m);
  const SparseBelief b0(m.initialBelief);
  Rng sample(3);
  const auto B = exploreBeliefs(ctx, b0, 40, 10, sample);
  std::vector<AlphaVector> gamma = blindPolicyVectors(ctx);
  AlphaMatrix gm(gamma);
  std::vector<double> before = valuesAt(gm, B);
  Rng rng(9);
  for (int pass = 0; pass < 60; ++pass) {
    std::vector<SparseBelief> visited;
    backUpGreedyTrajectories(ctx, gamma, gm, b0, {2, 20}, rng, &visited);
    EXPECT_FALSE(visited.empty());
    ASSERT_EQ(gm.size(), gamma.size());
    const std::vector<double> after = valuesAt(gm, B);
    for (size_t i = 0; i < B.size(); ++i) EXPECT_GE(after[i], before[i]);
    before = after;
  }
  EXPECT_NEAR(valueAt(gamma, m.initialBelief), 19.37137, 0.005 * 19.37137);
  // deterministic given the random stream
  std::vector<AlphaVector> g1 = blindPolicyVectors(ctx), g2 = g1;
  AlphaMatrix m1(g1), m2(g2);
  Rng r1(4), r2(4);
  EXPECT_EQ(backUpGreedyTrajectories(ctx, g1, m1, b0, {3, 15}, r1),
            backUpGreedyTrajectories(ctx, g2, m2, b0, {3, 15}, r2));
  ASSERT_EQ(g1.size(), g2.size());
  for (size_t j = 0; j < g1.size(); ++j) EXPECT_EQ(g1[j].values, g2[j].values);
  // the 0.1 signature, kept for plugins built against it, is the same run
  std::vector<AlphaVector> g3 = blindPolicyVectors(ctx);
  AlphaMatrix m3(g3);
  Rng r3(4);
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  backUpGreedyTrajectories(ctx, g3, m3, b0, 3, 15, r3);
#pragma GCC diagnostic pop
  ASSERT_EQ(g3.size(), g1.size());
  for (size_t j = 0; j < g1.size(); ++j) EXPECT_EQ(g3[j].values, g1[j].values);
}

// A free wait that commits to nothing (the compiled partitions' doNothing) is
// the best blind vector at b0 of a room: runs that follow it only revisit b0,
// so their backups learn nothing. With pastWaits they go on with random
// actions, and the backups of those beliefs, leaf to root, find what looking
// and committing is worth; but only the policy's own beliefs are reported.
TEST(Backup, GreedyRunsStepPastAWaitThatCommitsToNothing) {
  const Model m = roomModel(3, 1, 1.0, 9.0, 0.1, 0.05, 0.95, true);
  const BackupContext ctx(m);
  const SparseBelief b0(m.initialBelief);
  const std::vector<AlphaVector> blind = blindPolicyVectors(ctx);
  ASSERT_EQ(blind[bestVector(blind, b0)].action, ctx.numActions() - 1);  // the wait
  const AlphaMatrix blindMatrix(blind);
  for (bool pastWaits : {false, true}) {
    SCOPED_TRACE(pastWaits ? "past waits" : "waiting");
    Rng policyRng(6);
    const auto policyBeliefs = greedyTrajectoryBeliefs(ctx, blindMatrix, blind, b0, {5, 30, pastWaits}, policyRng);
    std::vector<AlphaVector> gamma = blind;
    AlphaMatrix gm(gamma);
    Rng rng(5);
    const size_t added = backUpGreedyTrajectories(ctx, gamma, gm, b0, {20, 30, pastWaits}, rng);
    if (!pastWaits) {
      ASSERT_EQ(policyBeliefs.size(), 5u * 30u);  // b0, again and again
      for (const auto& b : policyBeliefs) EXPECT_LT(l1Distance(b, b0), 1e-12);
      EXPECT_EQ(added, 0u);
      EXPECT_EQ(valueAt(gamma, m.initialBelief), 0.0);
    } else {
      EXPECT_TRUE(policyBeliefs.empty()) << policyBeliefs.size();  // each run left the policy at once
      EXPECT_GT(added, 0u);
      EXPECT_GT(valueAt(gamma, m.initialBelief), 1.0);
    }
  }
}

TEST(Backup, EmptyValueFunctionThrows) {
  const Model m = tigerModel();
  const BackupContext ctx(m);
  EXPECT_THROW(backup(ctx, std::vector<AlphaVector>{}, m.initialBelief), Error);
}

}  // namespace
}  // namespace semap::pomdp
