// The PBVI and Perseus plugins, loaded through the kernel's loader from the
// build tree's plugin folder: optimum on Tiger, factored IR = flattened joint
// model, serial = parallel, anytime termination.

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "semap/core/parallel.hpp"
#include "semap/plugin/loader.hpp"
#include "semap/pomdp/backup.hpp"
#include "semap/pomdp/io.hpp"
#include "test_models.hpp"

namespace semap {
namespace {

using semap::testing::roomModel;
using semap::testing::tigerModel;

std::shared_ptr<Solver> loadSolverPlugin(const std::string& name) {
  const std::filesystem::path file = std::filesystem::path(SEMAP_PLUGIN_DIR) / ("libsemap-" + name + ".so");
  std::shared_ptr<Plugin> plugin = loadPluginFile(file);
  auto solver = std::dynamic_pointer_cast<Solver>(plugin);
  if (!solver) throw Error(file.string() + " is not a solver");
  return solver;
}

// Every parameter at its default, overridden by `values`.
void configure(Solver& solver, const std::map<std::string, ParamValue>& values = {}) {
  ParamSet set(solver.parameters());
  for (const auto& [name, value] : values) set.set(name, value);
  solver.configure(set);
}

class SolverPlugin : public ::testing::TestWithParam<std::string> {};

TEST_P(SolverPlugin, DeclaresItself) {
  auto solver = loadSolverPlugin(GetParam());
  EXPECT_EQ(solver->info().name, GetParam());
  EXPECT_EQ(solver->info().category, Category::Solver);
  const Capabilities caps = solver->capabilities();
  EXPECT_TRUE(caps.anytime);
  EXPECT_TRUE(caps.informationRewards);
  EXPECT_TRUE(caps.parallel);
  EXPECT_FALSE(caps.upperBound);
  const auto specs = solver->parameters();
  ASSERT_FALSE(specs.empty());
  for (const auto& spec : specs) {
    EXPECT_FALSE(spec.help.empty()) << spec.name;
    ParamValue v = spec.defaultValue;
    EXPECT_FALSE(checkParam(spec, v).has_value()) << spec.name << ": default out of its own range";
  }
}

TEST_P(SolverPlugin, TigerWithinHalfPercentOfOptimum) {
  auto solver = loadSolverPlugin(GetParam());
  configure(*solver);
  const pomdp::Model m = tigerModel();
  pomdp::Termination t;
  t.timeLimitSeconds = 20;
  t.precision = 1e-4;
  const SolveResult r = solver->solve(m, m.initialBelief, t, 42);
  EXPECT_EQ(r.status, pomdp::SolveStatus::Converged) << r.message;
  EXPECT_NEAR(r.lowerBound, 19.37137, 0.005 * 19.37137) << r.message;
  EXPECT_FALSE(r.policy.empty());
  EXPECT_EQ(r.policy.numStates, 2);
  EXPECT_NEAR(r.policy.value(m.initialBelief), r.lowerBound, 1e-9);
  EXPECT_EQ(r.policy.action(m.initialBelief), 0);  // listen first
}

// Exact optima of the small benchmark files (Cassandra's pomdp-solve, VALUES.md).
TEST_P(SolverPlugin, BenchmarkFilesReachTheExactOptimum) {
  const std::vector<std::pair<std::string, double>> problems = {
      {"tiger.95.POMDP", 19.37137}, {"paint.95.POMDP", 3.29360},   {"parr95.95.POMDP", 7.20104},
      {"cheese.95.POMDP", 3.48621}, {"mini-hall2.POMDP", 2.71428}, {"stand-tiger.95.POMDP", 50.37724}};
  for (const auto& [file, optimum] : problems) {
    auto solver = loadSolverPlugin(GetParam());
    configure(*solver);
    const pomdp::Model m = pomdp::readPomdpFile(std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/" + file);
    pomdp::Termination t;
    t.timeLimitSeconds = 20;
    t.precision = 1e-4;
    const SolveResult r = solver->solve(m, m.initialBelief, t, 42);
    EXPECT_EQ(r.status, pomdp::SolveStatus::Converged) << file << ": " << r.message;
    // a lower bound: never above the optimum, and within 1% of it
    EXPECT_LE(r.lowerBound, optimum + 1e-3) << file;
    EXPECT_NEAR(r.lowerBound, optimum, 0.01 * std::abs(optimum)) << file << ": " << r.message;
    if (file == "tiger.95.POMDP") {
      EXPECT_NEAR(r.lowerBound, 19.37, 0.005 * 19.37);
    }
  }
}

TEST_P(SolverPlugin, FactoredIrMatchesFlattenedJointModel) {
  auto solver = loadSolverPlugin(GetParam());
  // belief sets big enough to converge on this 6-state room, small enough to be quick
  if (GetParam() == "pbvi")
    configure(*solver, {{"max_beliefs", int64_t{500}}});
  else
    configure(*solver, {{"beliefs", int64_t{300}}});
  const pomdp::Model factored = roomModel(2, 1);
  const pomdp::Model flat = pomdp::flattenInformationRewards(factored);
  pomdp::Termination t;
  t.timeLimitSeconds = 30;
  t.precision = 1e-4;
  const SolveResult rf = solver->solve(factored, factored.initialBelief, t, 1);
  const SolveResult rj = solver->solve(flat, flat.initialBelief, t, 1);
  EXPECT_EQ(rf.status, pomdp::SolveStatus::Converged) << rf.message;
  EXPECT_EQ(rj.status, pomdp::SolveStatus::Converged) << rj.message;
  // both are lower bounds on the same optimum, reached from different belief sets
  EXPECT_NEAR(rf.lowerBound, rj.lowerBound, 0.01 * std::abs(rj.lowerBound) + 0.01)
      << rf.message << " | " << rj.message;
  // the factored vectors carry one IR choice per factor
  for (const auto& alpha : rf.policy.vectors) {
    ASSERT_EQ(alpha.irChoices.size(), 1u);
    EXPECT_GE(alpha.irChoices[0], -1);
    EXPECT_LT(alpha.irChoices[0], 3);
  }
  // at b0 (uniform over 3 places) nothing is worth committing to
  const auto& best = rf.policy.vectors[rf.policy.best(factored.initialBelief)];
  EXPECT_EQ(best.irChoices[0], -1);
  EXPECT_GT(rf.lowerBound, 0.0);  // looking and then committing pays
}

TEST_P(SolverPlugin, SerialEqualsParallel) {
  auto solver = loadSolverPlugin(GetParam());
  configure(*solver);
  const pomdp::Model m = roomModel(2, 2);
  pomdp::Termination t;
  t.maxIterations = 15;
  const int before = parallel::threads();
  parallel::setThreads(1);
  const SolveResult serial = solver->solve(m, m.initialBelief, t, 9);
  parallel::setThreads(2);
  const SolveResult par = solver->solve(m, m.initialBelief, t, 9);
  parallel::setThreads(before);
  EXPECT_EQ(serial.lowerBound, par.lowerBound);
  ASSERT_EQ(serial.policy.size(), par.policy.size());
  for (size_t i = 0; i < serial.policy.size(); ++i) {
    EXPECT_EQ(serial.policy.vectors[i].action, par.policy.vectors[i].action);
    EXPECT_EQ(serial.policy.vectors[i].irChoices, par.policy.vectors[i].irChoices);
    EXPECT_TRUE(serial.policy.vectors[i].values == par.policy.vectors[i].values) << "vector " << i;
  }
}

TEST_P(SolverPlugin, SeedChangesNothingButSampling) {
  auto solver = loadSolverPlugin(GetParam());
  configure(*solver);
  const pomdp::Model m = roomModel(2, 2);
  pomdp::Termination t;
  t.maxIterations = 10;
  const SolveResult a = solver->solve(m, m.initialBelief, t, 5);
  const SolveResult b = solver->solve(m, m.initialBelief, t, 5);
  EXPECT_EQ(a.lowerBound, b.lowerBound);
  EXPECT_EQ(a.policy.size(), b.policy.size());
  EXPECT_EQ(a.iterations, 10);
  EXPECT_EQ(a.status, pomdp::SolveStatus::IterationLimit);
}

TEST_P(SolverPlugin, CancelledBeforeStartReturnsTheInitialBound) {
  auto solver = loadSolverPlugin(GetParam());
  configure(*solver);
  const pomdp::Model m = tigerModel();
  std::atomic<bool> cancel{true};
  pomdp::Termination t;
  t.cancel = &cancel;
  const SolveResult r = solver->solve(m, m.initialBelief, t, 1);
  EXPECT_EQ(r.status, pomdp::SolveStatus::Cancelled);
  ASSERT_FALSE(r.policy.empty());
  EXPECT_LE(r.lowerBound, 19.38);  // a valid lower bound
}

TEST_P(SolverPlugin, TimeLimitGivesAUsableLowerBound) {
  auto solver = loadSolverPlugin(GetParam());
  configure(*solver);
  const pomdp::Model m = roomModel(3, 3);
  pomdp::Termination t;
  t.timeLimitSeconds = 0.3;
  t.precision = 0;
  const SolveResult r = solver->solve(m, m.initialBelief, t, 1);
  EXPECT_EQ(r.status, pomdp::SolveStatus::TimeLimit) << r.message;
  ASSERT_FALSE(r.policy.empty());
  // never below the value of the worst start it began from
  EXPECT_GE(r.lowerBound, pomdp::minRewardVector(pomdp::BackupContext(m)).values[0] - 1e-9);
  EXPECT_NEAR(r.policy.value(m.initialBelief), r.lowerBound, 1e-9);
}

TEST_P(SolverPlugin, RejectsABeliefOfTheWrongSize) {
  auto solver = loadSolverPlugin(GetParam());
  configure(*solver);
  const pomdp::Model m = tigerModel();
  EXPECT_THROW(solver->solve(m, pomdp::Vector::Ones(3) / 3, {}, 1), Error);
}

// A model whose every belief spans all its states: "drift" moves the state
// one step on (mod S) with probability 0.5, "stay" keeps it; the one noisy
// reading depends on the state mod 3. From a uniform start the beliefs stay
// everywhere positive and rarely repeat.
pomdp::Model wideSupportModel(int states) {
  pomdp::Model m;
  m.name = "wide-support";
  for (int s = 0; s < states; ++s) m.stateNames.push_back("s" + std::to_string(s));
  m.actionNames = {"drift", "stay"};
  m.observationNames = {"low", "high"};
  std::vector<Eigen::Triplet<double>> drift, reading;
  for (int s = 0; s < states; ++s) {
    drift.emplace_back(s, s, 0.5);
    drift.emplace_back(s, (s + 1) % states, 0.5);
    const double high = 0.3 + 0.2 * (s % 3);
    reading.emplace_back(s, 0, 1 - high);
    reading.emplace_back(s, 1, high);
  }
  pomdp::SparseMatrix T(states, states), identity(states, states), O(states, 2);
  T.setFromTriplets(drift.begin(), drift.end());
  identity.setIdentity();
  O.setFromTriplets(reading.begin(), reading.end());
  m.transition = {T, identity};
  m.observation = {O, O};
  m.reward = Eigen::MatrixXd::Zero(states, 2);
  for (int s = 0; s < states; s += 3) m.reward(s, 1) = 1;
  m.discount = 0.9;
  m.initialBelief = pomdp::Vector::Constant(states, 1.0 / states);
  return m;
}

size_t beliefsIn(const std::string& message) { return std::stoul(message.substr(0, message.find(' '))); }

// Perseus's automatic belief set is 50 |S| clamped to [500, 10 000], but
// stops once the beliefs' supports add up to 2e6 states (at 500 at least):
// 10 000 beliefs of thousands of states each left a handful of stages in a
// 10 s budget. An explicit size is kept.
TEST(Perseus, TheAutomaticBeliefSetStopsAtTwoMillionSupportEntries) {
  auto solver = loadSolverPlugin("perseus");
  const pomdp::Model wide = wideSupportModel(1000);
  pomdp::Termination t;
  t.maxIterations = 1;
  configure(*solver, {{"policy_beliefs", ParamValue(int64_t{0})}, {"trajectory_backups", ParamValue(int64_t{0})}});
  const SolveResult automatic = solver->solve(wide, wide.initialBelief, t, 3);
  EXPECT_EQ(beliefsIn(automatic.message), 2000u) << automatic.message;  // 2e6 / 1000, not 10 000
  configure(*solver, {{"policy_beliefs", ParamValue(int64_t{0})},
                      {"trajectory_backups", ParamValue(int64_t{0})},
                      {"beliefs", ParamValue(int64_t{3000})}});
  const SolveResult fixed = solver->solve(wide, wide.initialBelief, t, 3);
  EXPECT_EQ(beliefsIn(fixed.message), 3000u) << fixed.message;
  const pomdp::Model narrow = wideSupportModel(30);  // 1 500 beliefs of 30 states: no cap
  configure(*solver, {{"policy_beliefs", ParamValue(int64_t{0})}, {"trajectory_backups", ParamValue(int64_t{0})}});
  const SolveResult small = solver->solve(narrow, narrow.initialBelief, t, 3);
  EXPECT_EQ(beliefsIn(small.message), 1500u) << small.message;
}

// A room of 8 waypoints with a free wait and the apartment's commit reward
// (0.19, beta 0.9), solved for `iterations` sweeps or stages (no time limit
// reached, so the result is the same on any machine).
SolveResult solveWaitingRoom(const std::string& solverName, bool pastWaits, int64_t iterations) {
  auto solver = loadSolverPlugin(solverName);
  const pomdp::Model room = roomModel(8, 1, 0.19, 1.71, 0.1, 0.05, 0.95, true);
  pomdp::Termination t;
  t.timeLimitSeconds = 120;
  t.maxIterations = iterations;
  configure(*solver, {{"past_waits", ParamValue(pastWaits)}});
  return solver->solve(room, room.initialBelief, t, 1);
}

// The compiled partitions' free doNothing is the best blind vector at b0, so
// PBVI's greedy runs waited there, and in this room its exploratory expansion
// never reached a belief from which looking pays: it kept the wait's 0.
// Stepping past the wait (past_waits, PBVI's default) finds a positive value.
TEST(Pbvi, StepsPastTheFreeWaitOfARoom) {
  const SolveResult off = solveWaitingRoom("pbvi", false, 120), on = solveWaitingRoom("pbvi", true, 120);
  EXPECT_EQ(off.lowerBound, 0.0) << off.message;
  EXPECT_GT(on.lowerBound, 0.03) << on.message;
}

// Perseus has the same rule, off by default (its random walks already
// explore; on the apartment's rooms it cost 0.2-1.2 %). On the same room its
// first 30 stages find nothing without it.
TEST(Perseus, CanStepPastTheFreeWaitOfARoom) {
  EXPECT_FALSE(ParamSet(loadSolverPlugin("perseus")->parameters()).getBool("past_waits"));
  const SolveResult off = solveWaitingRoom("perseus", false, 30), on = solveWaitingRoom("perseus", true, 30);
  EXPECT_EQ(off.lowerBound, 0.0) << off.message;
  EXPECT_GT(on.lowerBound, 0.1) << on.message;
}

// Every in-tree solver: set-up on a large model heeds the limits
class SolverSetUp : public ::testing::TestWithParam<std::string> {};

TEST_P(SolverSetUp, ALimitReachedWhileTheTablesAreBuiltGivesTheWorstRewardVector) {
  // a 120-byte .pomdp can declare millions of states: `--timeout 2` ran 14 s
  // of set-up before the first check of the clock
  auto solver = loadSolverPlugin(GetParam());
  configure(*solver);
  const pomdp::Model m = semap::testing::largeIdleModel(400000);
  pomdp::Termination t;
  t.timeLimitSeconds = 1e-3;  // far less than 800 000 table rows take
  const SolveResult r = solver->solve(m, m.initialBelief, t, 1);
  EXPECT_EQ(r.status, pomdp::SolveStatus::TimeLimit) << r.message;
  ASSERT_EQ(r.policy.size(), 1u);
  EXPECT_EQ(r.policy.vectors[0].action, 0);  // "stay": its worst reward is the best
  EXPECT_EQ(r.lowerBound, 0.0);
  EXPECT_NE(r.message.find("while building the backup tables"), std::string::npos) << r.message;

  // a cancel flag (Ctrl-C, --memory) already set: the same at once
  std::atomic<bool> cancel{true};
  pomdp::Termination c;
  c.cancel = &cancel;
  const SolveResult rc = solver->solve(m, m.initialBelief, c, 1);
  EXPECT_EQ(rc.status, pomdp::SolveStatus::Cancelled) << rc.message;
  ASSERT_EQ(rc.policy.size(), 1u);
  EXPECT_EQ(rc.lowerBound, 0.0);
}

// The solvers' stopping tests are relative to the values' scale where they
// must be (audit P): tiger scaled by 1e-12 is solved as tiger is, at a
// precision scaled alike (SARSOP's trials stopped at depth 1: it ran for
// ever); scaled by 1e12, PBVI and Perseus converge at the absolute 1e-3
// that rounding (an ulp of 2e13 is 0.004) already passes (Perseus never
// converged); a precision of 0 is met by an exact fixed point (it never was).
class SolverScale : public ::testing::TestWithParam<std::string> {};

pomdp::Model scaledTiger(double scale) {
  pomdp::Model m = tigerModel();
  m.reward *= scale;
  return m;
}

SolveResult solveTo(Solver& solver, const pomdp::Model& m, double precision) {
  pomdp::Termination t;
  t.timeLimitSeconds = 60;
  t.precision = precision;
  t.maxIterations = 2000000;
  return solver.solve(m, m.initialBelief, t, 42);
}

TEST_P(SolverScale, TinyRewardsAreSolvedAsTheirScaleIs) {
  auto solver = loadSolverPlugin(GetParam());
  configure(*solver);
  const SolveResult r = solveTo(*solver, scaledTiger(1e-12), 1e-16);
  EXPECT_EQ(r.status, pomdp::SolveStatus::Converged) << r.message;
  EXPECT_NEAR(r.lowerBound, 19.37137e-12, 0.005 * 19.37137e-12) << r.message;
  if (r.upperBound) {
    EXPECT_GE(*r.upperBound, 19.3713684e-12 * (1 - 1e-9));
  }
}

TEST_P(SolverPlugin, HugeRewardsConvergeAtWhatRoundingLeaves) {
  auto solver = loadSolverPlugin(GetParam());
  configure(*solver);
  const SolveResult r = solveTo(*solver, scaledTiger(1e12), 1e-3);
  EXPECT_EQ(r.status, pomdp::SolveStatus::Converged) << r.message;
  EXPECT_NEAR(r.lowerBound, 19.37137e12, 0.005 * 19.37137e12) << r.message;
}

TEST_P(SolverPlugin, APrecisionOfZeroIsMetByAnExactFixedPoint) {
  auto solver = loadSolverPlugin(GetParam());
  configure(*solver);
  pomdp::Model m = tigerModel();
  m.discount = 0;  // one step: the best reward at b0, exactly
  const SolveResult r = solveTo(*solver, m, 0);
  EXPECT_EQ(r.status, pomdp::SolveStatus::Converged) << r.message;
  EXPECT_DOUBLE_EQ(r.lowerBound, -1.0) << "listening is the best single step at (0.5, 0.5)";
}

INSTANTIATE_TEST_SUITE_P(All, SolverScale, ::testing::Values("pbvi", "perseus", "sarsop"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

INSTANTIATE_TEST_SUITE_P(All, SolverSetUp, ::testing::Values("pbvi", "perseus", "sarsop"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

INSTANTIATE_TEST_SUITE_P(PointBased, SolverPlugin, ::testing::Values("pbvi", "perseus"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace semap
