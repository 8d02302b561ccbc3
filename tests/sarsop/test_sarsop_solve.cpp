// Solver-level tests of the "sarsop" plugin, loaded as a plugin: convergence
// and brackets on the shared problems with known optimal values, the
// information-reward factorisation, serial == parallel, limits.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <memory>

#include "sarsop_engine.hpp"
#include "sarsop_models.hpp"
#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "semap/plugin/loader.hpp"
#include "semap/pomdp/io.hpp"

using namespace semap;
using namespace semap::sarsop;

namespace {

std::shared_ptr<Solver> loadSarsop(const std::map<std::string, ParamValue>& set = {}) {
  std::shared_ptr<Plugin> plugin = loadPluginFile(SEMAP_PLUGIN_DIR "/libsemap-sarsop.so");
  auto solver = std::dynamic_pointer_cast<Solver>(plugin);
  if (!solver) throw Error("libsemap-sarsop.so is not a solver");
  ParamSet params(solver->parameters());
  for (const auto& [k, v] : set) params.set(k, v);
  solver->configure(params);
  return solver;
}

SolveResult solveFor(Solver& solver, const pomdp::Model& model, double seconds, int64_t iterations = INT64_MAX,
                     double precision = pomdp::Termination().precision) {
  pomdp::Termination t;
  t.timeLimitSeconds = seconds;
  t.precision = precision;
  t.maxIterations = iterations;
  return solver.solve(model, model.initialBelief, t, 42);
}

}  // namespace

TEST(SarsopPlugin, DeclaresItselfAndItsParameters) {
  auto solver = loadSarsop();
  EXPECT_EQ(solver->info().name, "sarsop");
  const Capabilities c = solver->capabilities();
  EXPECT_TRUE(c.anytime);
  EXPECT_TRUE(c.upperBound);
  EXPECT_TRUE(c.informationRewards);
  std::map<std::string, ParamSpec> specs;
  for (const auto& p : solver->parameters()) specs[p.name] = p;
  // the target gap is the termination's precision, a general key of [solver]
  EXPECT_EQ(specs.count("precision"), 0u);
  EXPECT_DOUBLE_EQ(std::get<double>(specs["kappa"].defaultValue), 0.5);
  EXPECT_DOUBLE_EQ(std::get<double>(specs["delta"].defaultValue), 0.1);
  EXPECT_EQ(specs.count("prune_growth"), 1u);
  EXPECT_EQ(specs.count("sds_bins"), 1u);
}

TEST(SarsopPlugin, TigerConvergesAndBracketsTheOptimum) {
  auto solver = loadSarsop();
  const pomdp::Model m = pomdp::readPomdpFile(testmodels::sharedProblem("tiger.95.POMDP"));
  const SolveResult r = solveFor(*solver, m, 30);
  EXPECT_EQ(r.status, pomdp::SolveStatus::Converged) << r.message;
  ASSERT_TRUE(r.upperBound);
  EXPECT_LE(*r.upperBound - r.lowerBound, 1e-3);
  EXPECT_LE(r.lowerBound, 19.37137 + 1e-5);
  EXPECT_GE(*r.upperBound, 19.37137 - 1e-5);
  EXPECT_NEAR(r.lowerBound, 19.3714, 1e-3);
  EXPECT_NEAR(r.policy.value(m.initialBelief), r.lowerBound, 1e-9);
  // the tiger in code is the same problem
  const SolveResult again = solveFor(*solver, testmodels::tiger(), 30);
  EXPECT_NEAR(again.lowerBound, r.lowerBound, 1e-3);
}

struct ExactCase {
  const char* file;
  double value;  // Cassandra's pomdp-solve, exact (VALUES.md)
};

class SarsopExact : public ::testing::TestWithParam<ExactCase> {};

TEST_P(SarsopExact, BoundsBracketTheExactValue) {
  auto solver = loadSarsop();
  const pomdp::Model m = pomdp::readPomdpFile(testmodels::sharedProblem(GetParam().file));
  const SolveResult r = solveFor(*solver, m, 20);
  EXPECT_EQ(r.status, pomdp::SolveStatus::Converged) << r.message;
  ASSERT_TRUE(r.upperBound);
  EXPECT_LE(*r.upperBound - r.lowerBound, 1e-3 + 1e-12);
  // the exact values are given to 5 decimals
  EXPECT_LE(r.lowerBound, GetParam().value + 1e-5) << r.message;
  EXPECT_GE(*r.upperBound, GetParam().value - 1e-5) << r.message;
}

INSTANTIATE_TEST_SUITE_P(SharedProblems, SarsopExact,
                         ::testing::Values(ExactCase{"paint.95.POMDP", 3.29360}, ExactCase{"parr95.95.POMDP", 7.20104},
                                           ExactCase{"cheese.95.POMDP", 3.48621},
                                           ExactCase{"mini-hall2.POMDP", 2.71428},
                                           ExactCase{"stand-tiger.95.POMDP", 50.37724}),
                         [](const auto& testInfo) {
                           std::string n = testInfo.param.file;
                           n = n.substr(0, n.find(".POMDP"));
                           for (char& c : n)
                             if (!isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(SarsopPlugin, FactoredInformationRewardsMatchTheFlattenedModel) {
  // identical transitions make this room slow to close fully: solve both forms
  // to a gap of 0.05 and compare their brackets
  auto solver = loadSarsop();
  const pomdp::Model factored = testmodels::irRoom(2, 0.9);
  const pomdp::Model flat = pomdp::flattenInformationRewards(factored);
  ASSERT_EQ(flat.numActions(), 2 * 3 * 3);
  const SolveResult a = solveFor(*solver, factored, 30, INT64_MAX, 0.01);
  const SolveResult b = solveFor(*solver, flat, 30, INT64_MAX, 0.01);
  ASSERT_EQ(a.status, pomdp::SolveStatus::Converged) << a.message;
  ASSERT_EQ(b.status, pomdp::SolveStatus::Converged) << b.message;
  // both bracket the same optimum
  EXPECT_LE(a.lowerBound, *b.upperBound + 1e-9);
  EXPECT_LE(b.lowerBound, *a.upperBound + 1e-9);
  EXPECT_NEAR(a.lowerBound, b.lowerBound, 0.1);
  // the vectors record the IR choices, one per factor
  for (const auto& alpha : a.policy.vectors) EXPECT_EQ(alpha.irChoices.size(), 2u);
  // committing pays: the value is far above that of looking forever (-0.1 / 0.05 = -2)
  EXPECT_GT(a.lowerBound, 20.0);
}

TEST(SarsopPlugin, AFreeWaitingActionDoesNotTrapTheTrials) {
  // A free action that changes nothing (the compiled partitions' doNothing)
  // leaves the belief as it is, so its branch loops on its own node. Under a
  // loose upper bound r + g V_upper(b) beat every costly look, and until
  // 2026-12-22 every trial ended in such a loop: in a room of 5 places at
  // 0.75 accuracy the lower bound was 1.16 after 300 trials, under the 3.20
  // of the same room without the action. The loop now counts as "wait
  // forever", (r + IR)/(1 - g), exactly: 7.82 after 300 trials.
  auto solver = loadSarsop();
  const pomdp::Model looking = testmodels::irRoom(5, 0.75);
  const pomdp::Model waiting = testmodels::irRoom(5, 0.75, true);
  const SolveResult without = solveFor(*solver, looking, 60, 300, 1e-3);
  const SolveResult with = solveFor(*solver, waiting, 60, 300, 1e-3);
  ASSERT_EQ(with.status, pomdp::SolveStatus::IterationLimit) << with.message;
  // waiting adds a choice, so the optimum can only rise; the bounds still bracket it
  EXPECT_LE(with.lowerBound, *with.upperBound + 1e-9);
  EXPECT_LE(without.lowerBound, *with.upperBound + 1e-9);
  // and the trials find about as good a policy as without the action
  EXPECT_GT(with.lowerBound, without.lowerBound - 0.5)
      << "with wait " << with.lowerBound << ", without " << without.lowerBound;
  EXPECT_GT(with.lowerBound, 5.0);
}

TEST(SarsopPlugin, BoundsOfAHundredMillionStayFiniteAndOrdered) {
  // Commit rewards of 1e8 make values of 1e9, whose bounds cross by rounding
  // (1e-10 relative). Until 2026-12-25 every branch of a belief was then
  // pruned, its upper bound became -infinity and the solve failed (audit O:
  // a world's `commit reward 1e8`). The 1e-3 target gap lies below what the
  // updates' relative thresholds (1e-12) leave at 1e9, so that solve stops at
  // its trial limit, with bounds 1e-10 apart; at scale 1 it converges.
  auto solver = loadSarsop();
  for (double scale : {1.0, 1e8}) {
    const pomdp::Model room = testmodels::oneSpotRoom(scale);
    const SolveResult r = solveFor(*solver, room, 60, 20000, 1e-3);
    ASSERT_TRUE(r.upperBound) << r.message;
    EXPECT_TRUE(std::isfinite(*r.upperBound)) << r.message;
    EXPECT_TRUE(std::isfinite(r.lowerBound)) << r.message;
    if (scale == 1.0) {
      EXPECT_EQ(r.status, pomdp::SolveStatus::Converged) << r.message;
    }
    EXPECT_LE(r.lowerBound, *r.upperBound);
    EXPECT_LE(*r.upperBound - r.lowerBound, 1e-9 * std::abs(*r.upperBound) + 1e-3) << scale;
    EXPECT_GT(r.lowerBound, 15 * scale) << "it looks and commits";
  }
}

TEST(SarsopPlugin, ABeliefThatDriftsSlowlyIsNotAWaitForever) {
  // One action; s0 drifts to s1 with 1e-9 a step, s1 back with 1e-10; reward
  // -1 in s0, 1 in s1; discount 0.9999. Each belief is within 1e-9 of the
  // last, so with the tree's default quantum a successor shared its
  // parent's node, the branch counted as "repeat forever" and V(b0) came
  // out as 0 for both bounds (audit P). The quantum now keeps the error of
  // sharing under the target gap: V* = 0.0899902 (closed form), bracketed.
  pomdp::Model m;
  m.name = "drift";
  m.stateNames = {"s0", "s1"};
  m.actionNames = {"wait"};
  m.observationNames = {"o"};
  m.discount = 0.9999;
  m.reward = Eigen::MatrixXd(2, 1);
  m.reward << -1, 1;
  Eigen::MatrixXd t(2, 2), o(2, 1);
  t << 1 - 1e-9, 1e-9, 1e-10, 1 - 1e-10;
  o << 1, 1;
  m.transition.push_back(t.sparseView());
  m.observation.push_back(o.sparseView());
  m.initialBelief = pomdp::Vector::Constant(2, 0.5);
  // V* from the stationary split x* = 1/11 of s0 and the decay of the rest
  const double g = m.discount, x = 1.0 / 11, lambda = 1 - 1.1e-9;
  const double exact = (1 - 2 * x) / (1 - g) + 2 * (x - 0.5) / (1 - g * lambda);
  ASSERT_NEAR(exact, 0.0899902, 1e-6);
  auto solver = loadSarsop();
  const SolveResult r = solveFor(*solver, m, 20, 20000, 1e-3);
  ASSERT_TRUE(r.upperBound) << r.message;
  EXPECT_GE(*r.upperBound, exact - 1e-9) << r.message;
  EXPECT_LE(r.lowerBound, exact + 1e-9) << r.message;
  EXPECT_LE(r.lowerBound, *r.upperBound) << r.message;
}

TEST(SarsopPlugin, ABigOffsetIsNoReasonToStop) {
  // Tiger with 1e10 added to every reward: values of 2e11. A relative
  // floor of 1e-9 declared the 107 gap of the first bounds converged after
  // no trial (audit P); what stops it now is rounding's own level.
  pomdp::Model m = pomdp::readPomdpFile(testmodels::sharedProblem("tiger.95.POMDP"));
  m.reward.array() += 1e10;
  auto solver = loadSarsop();
  const SolveResult r = solveFor(*solver, m, 60, 300, 1e-3);
  ASSERT_TRUE(r.upperBound) << r.message;
  const double optimum = 1e10 / (1 - m.discount) + 19.3713684;
  EXPECT_GE(*r.upperBound, optimum - 1e-3);
  EXPECT_LE(r.lowerBound, optimum + 1e-3);
  EXPECT_GT(r.iterations, 0) << r.message;
  EXPECT_LT(*r.upperBound - r.lowerBound, 50) << "the trials close most of the 107";
  if (r.status == pomdp::SolveStatus::Converged) {
    EXPECT_LE(*r.upperBound - r.lowerBound, 1e-3 + 1e-14 * optimum);
  }
}

TEST(SarsopPlugin, AKappaOfOneIsRefused) {
  // kappa = 1 aims each trial at the upper bound itself: every trial stopped
  // at the root's first child and the bounds never moved (audit P)
  auto solver = loadSarsop();
  for (const auto& spec : solver->parameters())
    if (spec.name == "kappa") {
      ParamValue one = 1.0, most = 0.99;
      EXPECT_TRUE(checkParam(spec, one).has_value());
      EXPECT_FALSE(checkParam(spec, most).has_value());
    }
}

TEST(SarsopPlugin, SerialAndParallelGiveTheSameResult) {
  const pomdp::Model m = testmodels::randomModel(11, 300, 4, 4, 12);
  auto run = [&](int threads) {
    parallel::setThreads(threads);
    auto solver = loadSarsop();
    SolveResult r = solveFor(*solver, m, 1e9, 25);
    parallel::setThreads(0);
    return r;
  };
  const SolveResult serial = run(1), par = run(2);
  EXPECT_EQ(serial.iterations, par.iterations);
  EXPECT_DOUBLE_EQ(serial.lowerBound, par.lowerBound);
  EXPECT_DOUBLE_EQ(*serial.upperBound, *par.upperBound);
  ASSERT_EQ(serial.policy.size(), par.policy.size());
  for (size_t i = 0; i < serial.policy.size(); ++i) {
    EXPECT_EQ(serial.policy.vectors[i].action, par.policy.vectors[i].action);
    EXPECT_EQ(serial.policy.vectors[i].values, par.policy.vectors[i].values) << "vector " << i;
  }
}

TEST(SarsopPlugin, RespectsTheTimeLimitAndReportsProgress) {
  auto solver = loadSarsop({{"progress_interval", 0.1}});
  const pomdp::Model m = pomdp::readPomdpFile(testmodels::sharedProblem("hallway2.POMDP"));
  pomdp::Termination t;
  t.timeLimitSeconds = 1.0;
  int reports = 0;
  double lastLower = -1e300;
  bool monotone = true;
  const SolveResult r = solver->solve(m, m.initialBelief, t, 1, [&](const SolveProgress& p) {
    ++reports;
    monotone = monotone && p.lowerBound >= lastLower - 1e-12 && p.upperBound && *p.upperBound >= p.lowerBound;
    lastLower = p.lowerBound;
  });
  EXPECT_EQ(r.status, pomdp::SolveStatus::TimeLimit);
  EXPECT_LT(r.seconds, 2.0);  // generous: the check is that the limit stops it, not a timing
  EXPECT_GE(reports, 3);
  EXPECT_TRUE(monotone);
  ASSERT_TRUE(r.upperBound);
  EXPECT_LT(r.lowerBound, *r.upperBound);
  EXPECT_GT(r.lowerBound, 0.0);  // better than the blind policies (0 on hallway2)
}

TEST(SarsopPlugin, CancelAndIterationLimits) {
  auto solver = loadSarsop();
  const pomdp::Model m = pomdp::readPomdpFile(testmodels::sharedProblem("hallway.POMDP"));
  std::atomic<bool> cancel{true};
  pomdp::Termination t;
  t.cancel = &cancel;
  EXPECT_EQ(solver->solve(m, m.initialBelief, t, 1).status, pomdp::SolveStatus::Cancelled);
  const SolveResult r = solveFor(*solver, m, 1e9, 5);
  EXPECT_EQ(r.status, pomdp::SolveStatus::IterationLimit);
  EXPECT_EQ(r.iterations, 5);
}

TEST(SarsopPlugin, RefusesABadInitialBelief) {
  auto solver = loadSarsop();
  const pomdp::Model m = testmodels::tiger();
  pomdp::Termination t;
  EXPECT_THROW(solver->solve(m, pomdp::Vector::Constant(3, 1.0 / 3), t, 1), Error);
  EXPECT_THROW(solver->solve(m, pomdp::Vector::Constant(2, 0.7), t, 1), Error);
}
