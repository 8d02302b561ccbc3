// The simulation evaluator: exact values of simple policies, episodic
// scoring, IR rewards, and the same result serially and in parallel.

#include <gtest/gtest.h>

#include <cmath>

#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "semap/pomdp/evaluate.hpp"
#include "semap/pomdp/io.hpp"
#include "tiger_fixtures.hpp"

using namespace semap;
using namespace semap::pomdp;
using namespace semap::pomdp::fixtures;

namespace {

Policy constantPolicy(int states, int action) {
  Policy p;
  p.numStates = states;
  p.vectors.push_back({Vector::Zero(states), action, {}});
  return p;
}

}  // namespace

TEST(Evaluate, AlwaysListenIsExactlyTheGeometricSum) {
  Model m = tiger();
  EvaluateOptions o;
  o.runs = 50;
  o.horizon = 100;
  EvaluateResult r = evaluatePolicy(m, constantPolicy(2, 0), o);
  const double expected = -(1 - std::pow(0.95, 100)) / (1 - 0.95);
  EXPECT_NEAR(r.mean, expected, 1e-9);
  EXPECT_NEAR(r.ci95, 0.0, 1e-9);
  EXPECT_EQ(r.horizon, 100);
  EXPECT_EQ(r.runs, 50);
}

TEST(Evaluate, LookaheadActsOnTheValueFunctionNotTheVectorsAction) {
  // one zero vector labelled open-left: followed as labelled, the agent opens
  // a door every step. One step of lookahead on V = 0 compares R(b,a) alone:
  // opening the likelier door, 10 b - 100 (1 - b), beats listening (-1) only
  // when b > 0.9, which is exactly thresholdPolicy(); same seeds, same runs
  Model m = tiger();
  EvaluateOptions o;
  o.runs = 200;
  o.horizon = 100;
  const Policy openLeft = constantPolicy(2, 1);
  EXPECT_LT(evaluatePolicy(m, openLeft, o).mean, -100.0);
  const EvaluateResult threshold = evaluatePolicy(m, thresholdPolicy(), o);
  o.lookahead = true;
  const EvaluateResult r = evaluatePolicy(m, openLeft, o);
  EXPECT_GT(r.mean, 10.0);
  EXPECT_EQ(r.returns, threshold.returns);
}

// A goal reached on arrival, as hallway's: from `start`, `go` arrives in
// `goal` with probability 1/2 (reward 1 on arrival), and every action in
// `goal` goes back to `start`. Episodic scoring ends the run on arrival:
// E = sum_t gamma^t 0.5 * 0.5^t = 0.5 / (1 - 0.5 gamma). Ending at the first
// step whose R(s,a) > 0 instead (semap before audit I) scored a failed try as
// the end: 0.5, about half of it.
TEST(Evaluate, EpisodicScoringEndsOnArrivalInAGoal) {
  const Model m = parsePomdp(
      "discount: 0.95\nvalues: reward\nstates: start goal\nactions: go\nobservations: none\nstart: start\n"
      "T: go : start\n0.5 0.5\nT: go : goal : start 1\nO: go : * : none 1\nR: go : start : goal : * 1\n",
      "goal.pomdp");
  EXPECT_EQ(goalStates(m), (std::vector<char>{0, 1}));
  EvaluateOptions o;
  o.runs = 4000;
  o.scoring = Scoring::Episodic;
  o.seed = 5;
  const EvaluateResult r = evaluatePolicy(m, constantPolicy(2, 0), o);
  EXPECT_NEAR(r.mean, 0.5 / (1 - 0.5 * 0.95), 3 * r.ci95);
  EXPECT_NEAR(r.meanSteps, 2.0, 0.1) << "a geometric number of tries, 1/2 each";
  o.scoring = Scoring::Discounted;
  const EvaluateResult d = evaluatePolicy(m, constantPolicy(2, 0), o);
  EXPECT_GT(d.mean, 3.0) << "repeated visits count";
  // tiger has no goal state (listening stays): refused, not scored as discounted
  o.scoring = Scoring::Episodic;
  try {
    evaluatePolicy(tiger(), constantPolicy(2, 1), o);
    ADD_FAILURE() << "tiger scored episodically";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has none: score it 'discounted'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parseScoring("episodic"), Scoring::Episodic);
  EXPECT_EQ(toString(Scoring::Discounted), "discounted");
}

// Student's t for small samples, and no interval from one run.
TEST(Evaluate, TheIntervalUsesStudentsTAndOneRunHasNone) {
  EXPECT_NEAR(studentT975(1), 12.706, 1e-3);
  EXPECT_NEAR(studentT975(30), 2.042, 1e-3);
  EXPECT_NEAR(studentT975(31), 2.0395, 1e-3);
  EXPECT_NEAR(studentT975(120), 1.9799, 1e-3);
  EXPECT_NEAR(studentT975(1000000), 1.95996, 1e-4);
  for (int df = 1; df < 200; ++df) EXPECT_GT(studentT975(df), studentT975(df + 1)) << df;
  const Model m = tiger();
  EvaluateOptions o;
  o.runs = 5;
  o.seed = 3;
  const EvaluateResult r = evaluatePolicy(m, constantPolicy(2, 1), o);
  EXPECT_NEAR(r.ci95, studentT975(4) * r.stddev / std::sqrt(5.0), 1e-12);
  o.runs = 1;
  EXPECT_TRUE(std::isnan(evaluatePolicy(m, constantPolicy(2, 1), o).ci95));
}

// A discount near 1 asks for more steps than an int holds: the horizon is
// capped, not wrapped to 1 (audit I).
TEST(Evaluate, TheDefaultHorizonIsCappedNotWrapped) {
  Model m = tiger();
  m.discount = 0.99999999;
  EXPECT_EQ(defaultHorizon(m), kMaxDefaultHorizon);
  EXPECT_GT(discountedTail(m, kMaxDefaultHorizon), 0.01);
  m.discount = 0.95;
  EXPECT_LT(defaultHorizon(m), kMaxDefaultHorizon);
  EXPECT_LT(discountedTail(m, defaultHorizon(m)), 0.01);
  // rewards a trillion times smaller are scored over as many steps, not 1 (audit P)
  Model tiny = m;
  tiny.reward *= 1e-12;
  EXPECT_GT(defaultHorizon(tiny), 100);
  EXPECT_LT(discountedTail(tiny, defaultHorizon(tiny)), 1e-4 * 100e-12 / (1 - 0.95));
}

TEST(Evaluate, SerialAndParallelGiveTheSameResult) {
  Model m = tiger();
  EvaluateOptions o;
  o.runs = 300;
  o.seed = 42;
  parallel::setThreads(1);
  EvaluateResult serial = evaluatePolicy(m, thresholdPolicy(), o);
  parallel::setThreads(2);
  EvaluateResult par = evaluatePolicy(m, thresholdPolicy(), o);
  parallel::setThreads(0);
  EXPECT_EQ(serial.returns, par.returns);
  EXPECT_EQ(serial.mean, par.mean);
  EXPECT_EQ(serial.ci95, par.ci95);
  // a threshold policy near the optimum (19.37) on tiger
  EXPECT_GT(serial.mean, 10.0);
  EXPECT_LT(serial.mean, 19.37 + 3 * serial.ci95);
  o.seed = 43;
  EXPECT_NE(evaluatePolicy(m, thresholdPolicy(), o).returns, serial.returns);
}

TEST(Evaluate, InformationRewardsAreEarnedFromTheBelief) {
  Model m = tiger();
  m.informationRewards.push_back(tigerCommitFactor());
  EvaluateOptions o;
  o.runs = 400;
  o.horizon = 60;
  o.seed = 1;
  // always listening: the belief soon passes beta = 0.9 and commits pay on average
  EvaluateResult r = evaluatePolicy(m, constantPolicy(2, 0), o);
  const double listenOnly = -(1 - std::pow(0.95, 60)) / 0.05;
  EXPECT_GT(r.mean, listenOnly + 3 * r.ci95);
  EXPECT_LT(r.mean, listenOnly + (1 - std::pow(0.95, 60)) / 0.05);
}

TEST(Evaluate, BadPoliciesAreRefused) {
  Model m = tiger();
  EXPECT_THROW(evaluatePolicy(m, Policy{}), semap::ModelError);
  EXPECT_THROW(evaluatePolicy(m, constantPolicy(3, 0)), semap::ModelError);
  EXPECT_THROW(evaluatePolicy(m, constantPolicy(2, 5)), semap::ModelError);
  EXPECT_GT(defaultHorizon(m), 100);
}
