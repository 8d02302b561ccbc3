// Conformance of every solver plugin: tiger.95's value, anytime behaviour
// under time, iteration and cancel limits, serial = parallel, POMDP-IR.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>

#include "conformance.hpp"
#include "semap/core/parallel.hpp"
#include "semap/core/seeder.hpp"
#include "semap/pomdp/model.hpp"

using namespace semap;
using namespace semap::conformance;

namespace {

pomdp::SparseMatrix dense(const std::vector<std::vector<double>>& rows) {
  pomdp::SparseMatrix m(static_cast<int>(rows.size()), static_cast<int>(rows[0].size()));
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < rows[i].size(); ++j)
      if (rows[i][j] != 0) m.insert(static_cast<int>(i), static_cast<int>(j)) = rows[i][j];
  m.makeCompressed();
  return m;
}

/// Kaelbling, Littman & Cassandra's tiger with discount 0.95 (tiger.95.POMDP):
/// V(b0) = 19.37 (APPL SARSOP: 19.3711 <= V <= 19.3721).
pomdp::Model tiger() {
  pomdp::Model m;
  m.name = "tiger.95";
  m.stateNames = {"tiger-left", "tiger-right"};
  m.actionNames = {"listen", "open-left", "open-right"};
  m.observationNames = {"tiger-left", "tiger-right"};
  auto reset = dense({{0.5, 0.5}, {0.5, 0.5}});
  auto uniform = dense({{0.5, 0.5}, {0.5, 0.5}});
  m.transition = {dense({{1, 0}, {0, 1}}), reset, reset};
  m.observation = {dense({{0.85, 0.15}, {0.15, 0.85}}), uniform, uniform};
  m.reward.resize(2, 3);
  m.reward << -1, -100, 10,
              -1, 10, -100;
  m.discount = 0.95;
  m.initialBelief = pomdp::Vector::Constant(2, 0.5);
  return m;
}

/// A random POMDP with dense rows: too large to converge in a fraction of a second.
pomdp::Model randomModel(int S, int A, int O, uint64_t seed) {
  Rng rng = Seeder(seed).stream("random-model");
  std::uniform_real_distribution<double> u(0.0, 1.0);
  pomdp::Model m;
  m.name = "random";
  for (int s = 0; s < S; ++s) m.stateNames.push_back("s" + std::to_string(s));
  for (int a = 0; a < A; ++a) m.actionNames.push_back("a" + std::to_string(a));
  for (int o = 0; o < O; ++o) m.observationNames.push_back("o" + std::to_string(o));
  auto row = [&](int n) {
    std::vector<double> r(n);
    double sum = 0;
    for (auto& x : r) sum += (x = u(rng) + 1e-3);
    for (auto& x : r) x /= sum;
    return r;
  };
  for (int a = 0; a < A; ++a) {
    std::vector<std::vector<double>> t, o;
    for (int s = 0; s < S; ++s) t.push_back(row(S));
    for (int s = 0; s < S; ++s) o.push_back(row(O));
    m.transition.push_back(dense(t));
    m.observation.push_back(dense(o));
  }
  m.reward.resize(S, A);
  for (int s = 0; s < S; ++s)
    for (int a = 0; a < A; ++a) m.reward(s, a) = 10 * u(rng) - 5;
  m.discount = 0.95;
  m.initialBelief = pomdp::Vector::Constant(S, 1.0 / S);
  return m;
}

/// Where is the cup: at A or B. Looking tells right with 0.8; an IR factor
/// rewards committing to the true place (R_c = 1, R_i = 3: commit when the
/// belief exceeds 0.75). Moving costs 0.1.
pomdp::Model cupWithInformationReward() {
  pomdp::Model m;
  m.name = "cup-ir";
  m.stateNames = {"cup-at-A", "cup-at-B"};
  m.actionNames = {"look", "wait"};
  m.observationNames = {"seen-A", "seen-B"};
  auto stay = dense({{1, 0}, {0, 1}});
  m.transition = {stay, stay};
  m.observation = {dense({{0.8, 0.2}, {0.2, 0.8}}), dense({{0.5, 0.5}, {0.5, 0.5}})};
  m.reward.resize(2, 2);
  m.reward << -0.1, 0,
              -0.1, 0;
  m.discount = 0.9;
  m.initialBelief = pomdp::Vector::Constant(2, 0.5);
  pomdp::InformationRewardFactor f;
  f.name = "commit_cup";
  f.choiceNames = {"A", "B"};
  pomdp::Vector rA(2), rB(2);
  rA << 1, -3;
  rB << -3, 1;
  f.rewards = {rA, rB};
  m.informationRewards = {f};
  return m;
}

pomdp::Termination limits(double seconds, int64_t iterations = std::numeric_limits<int64_t>::max()) {
  pomdp::Termination t;
  t.timeLimitSeconds = seconds;
  t.maxIterations = iterations;
  t.precision = 1e-3;
  return t;
}

class SolverConformance : public ::testing::TestWithParam<PluginManifest> {
 protected:
  void TearDown() override { parallel::setThreads(0); }
};

}  // namespace

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SolverConformance);

// The folder under test holds something to check, and nothing broken: a
// library without its manifest would otherwise be skipped silently.
TEST(ConformanceInventory, TheFolderHoldsPluginsAndNoBrokenFiles) {
  PluginScan scan = scanPluginFolders({pluginFolder()});
  for (const auto& problem : scan.problems) ADD_FAILURE() << problem.message;
  if (folderGiven()) {
    EXPECT_FALSE(scan.plugins.empty()) << "no plugins in SEMAP_CONFORMANCE_DIR=" << pluginFolder().string();
  }
  for (const auto& m : scan.plugins)
    std::cout << "checking " << toString(m.category) << " plugin '" << m.name << "' (" << m.library.string() << ")\n";
}

// What every semap command checks before it uses a plugin: the loader
// accepts it and its manifest still describes the library (a hand-edited or
// stale manifest, info() disagreeing with the descriptor). A plugin refused
// here has none of its conformance tests run.
TEST(ConformanceInventory, EveryPluginPassesSemapPluginsCheck) {
  for (const auto& m : scanPluginFolders({pluginFolder()}).plugins)
    if (auto refusal = refusalOf(m))
      ADD_FAILURE() << "semap plugins --check refuses " << toString(m.category) << " plugin '" << m.name
                    << "', so its conformance tests were not run: " << *refusal;
}

TEST(ConformanceInventory, SolverPlugins) {
  auto found = pluginsOf(Category::Solver);
  if (found.empty()) GTEST_SKIP() << "no solver plugins in " << pluginFolder().string() << ": nothing to check";
  for (const auto& m : found) EXPECT_FALSE(m.summary.empty()) << m.name << " has no summary";
}

TEST_P(SolverConformance, DeclaredParametersHaveValidDefaults) {
  auto solver = load<Solver>(GetParam());
  checkDeclaredParameters(GetParam(), *solver);
  EXPECT_EQ(solver->info().category, Category::Solver);
}

TEST_P(SolverConformance, SolvesTigerWithinHalfAPercent) {
  auto solver = load<Solver>(GetParam());
  pomdp::Model m = tiger();
  SolveResult r = solver->solve(m, m.initialBelief, limits(30), 1);
  ASSERT_NE(r.status, pomdp::SolveStatus::Failed) << r.message;
  const double value = r.policy.value(m.initialBelief);
  EXPECT_NEAR(value, 19.37, 0.005 * 19.37) << GetParam().name << " policy value at b0";
  EXPECT_NEAR(r.lowerBound, value, 1e-6 * std::max(1.0, std::abs(value)))
      << "lowerBound must be the policy's value at the initial belief";
  if (solver->capabilities().upperBound) {
    ASSERT_TRUE(r.upperBound) << "declares an upper bound but reports none";
    EXPECT_GE(*r.upperBound, r.lowerBound - 1e-6);
    EXPECT_GE(*r.upperBound, 19.37 * 0.995);
    EXPECT_LE(*r.upperBound, 19.3721 * 1.005);
  }
  // listening is optimal at the uniform belief
  EXPECT_EQ(m.actionNames[r.policy.action(m.initialBelief)], "listen");
}

TEST_P(SolverConformance, ReturnsUnderATimeLimit) {
  auto solver = load<Solver>(GetParam());
  pomdp::Model m = randomModel(40, 4, 6, 3);
  const double limit = 0.3;
  auto start = std::chrono::steady_clock::now();
  SolveResult r = solver->solve(m, m.initialBelief, limits(limit), 1);
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // a generous bound: the contract is "returns", not a timing
  EXPECT_LT(elapsed, limit + 10.0) << GetParam().name << " ignored its time limit";
  ASSERT_NE(r.status, pomdp::SolveStatus::Failed) << r.message;
  EXPECT_TRUE(r.status == pomdp::SolveStatus::TimeLimit || r.status == pomdp::SolveStatus::Converged)
      << "status " << static_cast<int>(r.status);
  EXPECT_FALSE(r.policy.empty());
  // a lower bound on a model whose rewards are at least -5
  EXPECT_GE(r.lowerBound, -5.0 / (1 - m.discount) - 1e-6);
}

TEST_P(SolverConformance, StopsWhenCancelledOrOutOfIterations) {
  auto solver = load<Solver>(GetParam());
  pomdp::Model m = randomModel(40, 4, 6, 4);
  std::atomic<bool> cancel{true};
  pomdp::Termination t = limits(30);
  t.cancel = &cancel;
  auto start = std::chrono::steady_clock::now();
  SolveResult r = solver->solve(m, m.initialBelief, t, 1);
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(elapsed, 10.0) << "a set cancel flag was not honoured";
  EXPECT_TRUE(r.status == pomdp::SolveStatus::Cancelled || r.status == pomdp::SolveStatus::Converged ||
              r.status == pomdp::SolveStatus::Failed)
      << "status " << static_cast<int>(r.status);

  SolveResult one = solver->solve(m, m.initialBelief, limits(30, 1), 1);
  EXPECT_TRUE(one.status == pomdp::SolveStatus::IterationLimit || one.status == pomdp::SolveStatus::Converged)
      << "status " << static_cast<int>(one.status);
  if (solver->capabilities().anytime) {
    EXPECT_FALSE(one.policy.empty()) << "anytime, but no policy after one iteration";
  }
}

TEST_P(SolverConformance, SerialAndParallelGiveTheSameValue) {
  auto solver = load<Solver>(GetParam());
  pomdp::Model m = tiger();
  parallel::setThreads(1);
  SolveResult serial = solver->solve(m, m.initialBelief, limits(30), 7);
  parallel::setThreads(2);
  SolveResult parallel2 = solver->solve(m, m.initialBelief, limits(30), 7);
  ASSERT_NE(serial.status, pomdp::SolveStatus::Failed);
  ASSERT_NE(parallel2.status, pomdp::SolveStatus::Failed);
  double a = serial.policy.value(m.initialBelief), b = parallel2.policy.value(m.initialBelief);
  if (solver->capabilities().deterministic) {
    EXPECT_NEAR(a, b, 1e-6 * std::max(1.0, std::abs(a))) << "--threads 1 and --threads 2 differ";
  } else {
    EXPECT_NEAR(a, b, 0.005 * std::abs(a));
  }
}

TEST_P(SolverConformance, InformationRewardsMatchTheFlattenedModel) {
  // every solver: one that does not declare informationRewards is given the
  // flattened model by the kernel, and its policy split back into IR choices
  auto solver = load<Solver>(GetParam());
  pomdp::Model ir = cupWithInformationReward();
  pomdp::Model flat = pomdp::flattenInformationRewards(ir);
  SolveResult a = solver->solve(ir, ir.initialBelief, limits(30), 1);
  SolveResult b = solver->solve(flat, flat.initialBelief, limits(30), 1);
  ASSERT_NE(a.status, pomdp::SolveStatus::Failed) << a.message;
  ASSERT_NE(b.status, pomdp::SolveStatus::Failed) << b.message;
  double va = a.policy.value(ir.initialBelief), vb = b.policy.value(flat.initialBelief);
  EXPECT_NEAR(va, vb, 0.005 * std::max(1.0, std::abs(vb))) << "factored IR and flattened values differ";
  for (const auto& alpha : a.policy.vectors)
    EXPECT_EQ(alpha.irChoices.size(), ir.informationRewards.size()) << "alpha vectors must carry their IR choices";
}

INSTANTIATE_TEST_SUITE_P(Plugins, SolverConformance, ::testing::ValuesIn(pluginsOf(Category::Solver)), testName);
