// The world compiler: the program it writes, the probabilities it reads back
// by inference, and the POMDP-IR it generates, checked against closed forms
// computed independently here.
#include <gtest/gtest.h>

#include <cmath>

#include "semap/compile/compiler.hpp"
#include "semap/core/error.hpp"
#include "semap/logic/engine.hpp"
#include "semap/plugin/loader.hpp"

using namespace semap;

namespace {

/// Two rooms joined by a door: kitchen (table, cabinet), hall (shelf); two objects.
world::WorldModel smallHouse() {
  world::WorldModel w;
  w.name = "small";
  w.rooms = {{"kitchen", {}}, {"hall", {}}};
  w.placements = {{"table", 0, {0, 0}, {}}, {"cabinet", 0, {2, 0}, {}}, {"shelf", 1, {5, 0}, {}}};
  world::Connection door;
  door.from = 0;
  door.to = 1;
  door.fromSide = {3, 0};
  door.toSide = {3, 0};
  door.pointGiven = true;
  door.distance = 0;
  w.connections = {door};
  world::Object cup;
  cup.name = "cup";
  cup.kind = "mug";
  cup.volumeLitres = 0.3;
  cup.placements = {0, 1, 2};
  world::Object box;
  box.name = "box";
  box.kind = "box";
  box.volumeLitres = 3.0;
  box.placements = {0, 1, 2};
  w.objects = {cup, box};
  w.sensor.maxDetection = 0.9;
  w.sensor.distanceDecay = 0.5;
  w.sensor.referenceVolume = 1.0;
  w.sensor.falsePositive = 0.05;
  w.sensor.range = 3.5;
  w.objective.beta = 0.9;
  w.objective.commitReward = 1.0;
  return w;
}

/// The small house with the task "carry the cup next to the box" (reward 10).
world::WorldModel taskHouse() {
  auto w = smallHouse();
  w.objective.kind = world::Objective::Kind::Task;
  w.objective.carried = 0;  // cup
  w.objective.target = 1;   // box
  w.objective.taskReward = 10;
  return w;
}

std::shared_ptr<InferenceBackend> exact() { return loadInferenceBackend("exact"); }

}  // namespace

TEST(Compiler, ProgramIsValidProblogWithTheInitialBelief) {
  auto w = smallHouse();
  compile::Compiler c(w, exact());
  std::string text = c.problogProgram(compile::GlobalBelief::initial(w));
  logic::Program program;
  DiagnosticSink sink;
  ASSERT_TRUE(program.loadString(text, sink, "small.pl")) << sink.renderToString() << text;
  auto backend = exact();
  InferenceResult r = logic::evaluate(program, *backend);
  ASSERT_EQ(r.marginals.size(), 6u);
  for (const auto& m : r.marginals) EXPECT_NEAR(m.probability, 1.0 / 3.0, 1e-9) << m.query;
}

TEST(Compiler, DetectionByInferenceMatchesTheSensorLaw) {
  auto w = smallHouse();
  compile::Compiler c(w, exact());
  for (int o = 0; o < 2; ++o)
    for (int q = 0; q < 3; ++q)
      for (int r = 0; r < 3; ++r) {
        double d = w.travelDistance(r, q);
        double expected = w.sensor.probabilityYes(d, w.objects[o].volumeLitres);
        EXPECT_NEAR(c.detectionProbability(o, q, r), expected, 1e-9) << "object " << o << " at " << q << " robot " << r;
      }
  // closer is likelier, bigger is likelier
  EXPECT_GT(c.detectionProbability(0, 0, 0), c.detectionProbability(0, 1, 0));
  EXPECT_GT(c.detectionProbability(1, 0, 0), c.detectionProbability(0, 0, 0));
}

// A prior that puts an object at one placement for sure ("I know where it
// is") leaves its other placements at 0; the detection table is conditioned
// on the location, so it is the same as with any prior, and the partitions
// compile (they failed with "the evidence has probability 0" before).
TEST(Compiler, APriorOfZeroSomewhereKeepsTheDetectionTable) {
  auto w = smallHouse();
  w.objects[0].prior = {1.0, 0.0, 0.0};
  w.objects[1].prior = {0.0, 0.5, 0.5};
  compile::Compiler c(w, exact());
  for (int o = 0; o < 2; ++o)
    for (int q = 0; q < 3; ++q)
      for (int r = 0; r < 3; ++r)
        EXPECT_NEAR(c.detectionProbability(o, q, r),
                    w.sensor.probabilityYes(w.travelDistance(r, q), w.objects[o].volumeLitres), 1e-9)
            << "object " << o << " at " << q << " robot " << r;
  w.partitions = {{"a", {0, 1}, {}}, {"b", {2}, {}}};
  compile::Compiler withParts(w, exact());
  for (const auto& part : w.partitions) EXPECT_NO_THROW(withParts.compilePartition(part)) << part.name;
}

TEST(Compiler, PosteriorIsBayesWithTheSensorLaw) {
  auto w = smallHouse();
  compile::Compiler c(w, exact());
  auto prior = compile::GlobalBelief::initial(w);
  // seen from the table, then not seen from the cabinet
  std::vector<compile::Observation> obs{{0, 0, true}, {1, 0, false}};
  auto post = c.posterior(prior, obs);
  std::vector<double> expected(3);
  double total = 0;
  for (int q = 0; q < 3; ++q) {
    double p1 = w.sensor.probabilityYes(w.travelDistance(0, q), w.objects[0].volumeLitres);
    double p2 = w.sensor.probabilityYes(w.travelDistance(1, q), w.objects[0].volumeLitres);
    expected[q] = prior.perObject[0][q] * p1 * (1 - p2);
    total += expected[q];
  }
  for (int q = 0; q < 3; ++q) EXPECT_NEAR(post.perObject[0][q], expected[q] / total, 1e-9) << q;
  // the other object is untouched
  for (int q = 0; q < 3; ++q) EXPECT_NEAR(post.perObject[1][q], 1.0 / 3.0, 1e-12);
}

TEST(Compiler, PosteriorConditionsOnLocationFactsFromActions) {
  auto w = smallHouse();
  compile::Compiler c(w, exact());
  auto prior = compile::GlobalBelief::initial(w);
  prior.perObject[0] = {0.5, 0.3, 0.2};
  using Kind = compile::Observation::Kind;
  // seen from the table, and a place beside it at the cabinet failed: not there
  std::vector<compile::Observation> obs{{0, 0, true, Kind::Camera}, {1, 0, false, Kind::Location}};
  auto post = c.posterior(prior, obs);
  std::vector<double> expected(3);
  double total = 0;
  for (int q = 0; q < 3; ++q) {
    const double p1 = w.sensor.probabilityYes(w.travelDistance(0, q), w.objects[0].volumeLitres);
    expected[q] = q == 1 ? 0.0 : prior.perObject[0][q] * p1;
    total += expected[q];
  }
  for (int q = 0; q < 3; ++q) EXPECT_NEAR(post.perObject[0][q], expected[q] / total, 1e-9) << q;
  // a grasp that succeeded at the table: there for certain, whatever the camera said
  auto there = c.posterior(prior, {{1, 0, false, Kind::Camera}, {0, 0, true, Kind::Location}});
  EXPECT_NEAR(there.perObject[0][0], 1.0, 1e-12);
  EXPECT_NEAR(there.perObject[0][1] + there.perObject[0][2], 0.0, 1e-12);
  for (int q = 0; q < 3; ++q) EXPECT_NEAR(there.perObject[1][q], 1.0 / 3.0, 1e-12) << "the other object is untouched";
  // contradictory facts: P(e) = 0
  EXPECT_THROW(c.posterior(prior, {{0, 0, true, Kind::Location}, {0, 0, false, Kind::Location}}), ModelError);
  const std::string text = c.problogProgram(prior, obs);
  EXPECT_NE(text.find("evidence(at(cup,cabinet),false)."), std::string::npos) << text;
}

TEST(Compiler, PartitionModelHasThePaperStructure) {
  auto w = smallHouse();
  compile::Compiler c(w, exact());
  world::Partition kitchen{"kitchen", {0, 1}, {}};
  compile::CompiledPartition p = c.compilePartition(kitchen);
  // robot 2 waypoints x (2 placements + none)^2 objects
  EXPECT_EQ(p.model.numStates(), 2 * 3 * 3);
  EXPECT_EQ(p.model.numObservations(), 4);
  ASSERT_EQ(p.model.numActions(), 4);  // move x2, perceive, doNothing
  EXPECT_EQ(p.model.actionNames[2], "perceive");
  ASSERT_EQ(p.model.informationRewards.size(), 2u);
  EXPECT_EQ(p.model.informationRewards[0].choiceNames.size(), 3u);  // table, cabinet, none
  EXPECT_NO_THROW(p.model.validate());
  auto size = compile::partitionSize(w, kitchen);
  EXPECT_EQ(size.states, static_cast<size_t>(p.model.numStates()));

  // R_i = 9 R_c: a commit to the true value earns 1, a wrong one costs 9
  int s = p.encodeState({0, 1, 2});  // robot at table, cup at cabinet, box none
  const auto& irCup = p.model.informationRewards[0];
  EXPECT_DOUBLE_EQ(irCup.rewards[1](s), 1.0);
  EXPECT_DOUBLE_EQ(irCup.rewards[0](s), -9.0);
  const auto& irBox = p.model.informationRewards[1];
  EXPECT_DOUBLE_EQ(irBox.rewards[2](s), 1.0);

  // perceiving from the table with the cup at the cabinet: P(cup seen) by the law
  int perceive = 2;
  double pYes = w.sensor.probabilityYes(w.travelDistance(0, 1), 0.3);
  double pBoxNone = 0.5 * (w.sensor.probabilityYes(w.travelDistance(0, 2), 3.0));  // none = shelf only, averaged
  (void)pBoxNone;
  int seenCupOnly = p.encodeObservation({true, false});
  double expectedObs = pYes * (1 - w.sensor.probabilityYes(w.travelDistance(0, 2), 3.0));
  EXPECT_NEAR(p.model.observation[perceive].coeff(s, seenCupOnly), expectedObs, 1e-9);
  // moving observes nothing
  EXPECT_NEAR(p.model.observation[0].coeff(s, p.encodeObservation({false, false})), 1.0, 1e-12);
  // moving costs distance x cost per metre
  EXPECT_NEAR(p.model.reward(s, 1), -w.robot.moveCostPerMetre * 2.0, 1e-12);
}

TEST(Compiler, TaskModelDeliversOnlyWhereTheTargetIs) {
  auto w = taskHouse();
  compile::Compiler c(w, exact());
  world::Partition kitchen{"kitchen", {0, 1}, {}};
  auto p = c.compilePartition(kitchen);
  ASSERT_TRUE(p.hasGripper);
  EXPECT_TRUE(p.model.informationRewards.empty());
  EXPECT_NO_THROW(p.model.validate());
  const int grasp = 4, place = 5;
  ASSERT_EQ(p.model.actionNames[grasp], "grasp_cup");
  // robot at table, cup at table, box at cabinet, gripper empty: grasp picks it up
  int s = p.encodeState({0, 0, 1, 0});
  int held = p.encodeState({0, 0, 1, 1});
  EXPECT_NEAR(p.model.transition[grasp].coeff(s, held), 1.0, 1e-12);
  // holding at the cabinet where the box is: place delivers with the reward
  int atBox = p.encodeState({1, 0, 1, 1});
  EXPECT_NEAR(p.model.reward(atBox, place), 10 - w.robot.placeCost, 1e-12);
  EXPECT_NEAR(p.model.transition[place].coeff(atBox, p.encodeState({1, 1, 1, 2})), 1.0, 1e-12);
  // holding at the table (box elsewhere): no reward, and the robot keeps the cup
  EXPECT_NEAR(p.model.reward(held, place), -w.robot.placeCost, 1e-12);
  EXPECT_NEAR(p.model.transition[place].coeff(held, held), 1.0, 1e-12);
}

TEST(Compiler, TheInitialBeliefHoldsTheKnowledgesEvidence) {
  // "the cup is in the kitchen" as knowledge: the run and every partition's
  // model start from the priors conditioned on it, as the exported program
  // does (they started from the unconditioned priors, audit O)
  auto w = smallHouse();
  w.knowledge.push_back(
      {"in_kitchen :- at(cup, table).\nin_kitchen :- at(cup, cabinet).\n"
       "evidence(in_kitchen, true).\n",
       {"<test>", 1, 1}});
  compile::Compiler c(w, exact());
  const compile::GlobalBelief& b0 = c.initialBelief();
  ASSERT_EQ(b0.perObject.size(), 2u);
  EXPECT_NEAR(b0.perObject[0][0], 0.5, 1e-12);
  EXPECT_NEAR(b0.perObject[0][1], 0.5, 1e-12);
  EXPECT_NEAR(b0.perObject[0][2], 0.0, 1e-12);
  for (double p : b0.perObject[1]) EXPECT_NEAR(p, 1.0 / 3, 1e-12) << "the box is not in the evidence";
  const auto hall = c.compilePartition({"hall", {2}, {}});
  EXPECT_NEAR(hall.factored.initialBelief.at(1).at(0), 0.0, 1e-12) << "the cup cannot be on the shelf";
  EXPECT_NEAR(hall.factored.initialBelief.at(1).at(1), 1.0, 1e-12) << "it is outside the hall";
  // the exported program says the same
  const std::string text = c.problogProgram(compile::GlobalBelief::initial(w));
  EXPECT_NE(text.find("evidence(in_kitchen, true)"), std::string::npos);
  // knowledge without evidence leaves the priors
  auto plain = smallHouse();
  plain.knowledge.push_back({"near_table(X) :- at(X, table).\n", {"<test>", 1, 1}});
  compile::Compiler d(plain, exact());
  EXPECT_NEAR(d.initialBelief().perObject[0][2], 1.0 / 3, 1e-12);
}

TEST(Compiler, TaskModelNeverPutsTheCarriedObjectWhereItCannotBe) {
  // The cup may be at the table or the shelf, not in the cabinet: held there
  // it is seen as anywhere at distance 0 (the compile used to ask for its
  // detection at the cabinet and fail, audit O), and a place beside the box
  // in the cabinet fails: the robot keeps the cup, for no reward.
  auto w = taskHouse();
  w.objects[0].placements = {0, 2};
  compile::Compiler c(w, exact());
  world::Partition kitchen{"kitchen", {0, 1}, {}};
  compile::CompiledPartition p;
  ASSERT_NO_THROW(p = c.compilePartition(kitchen));
  EXPECT_NO_THROW(p.model.validate());
  int place = -1;
  for (int a = 0; a < p.model.numActions(); ++a)
    if (p.actions.at(a).kind == compile::DomainAction::Kind::Place) place = a;
  ASSERT_GE(place, 0);
  // state: robot, cup (table, none), box (table, cabinet, none), gripper
  const int heldAtCabinetBoxThere = p.encodeState({1, 0, 1, 1});
  EXPECT_NEAR(p.model.reward(heldAtCabinetBoxThere, place), -w.robot.placeCost, 1e-12);
  EXPECT_NEAR(p.model.transition[place].coeff(heldAtCabinetBoxThere, heldAtCabinetBoxThere), 1.0, 1e-12);
  const int heldAtTableBoxThere = p.encodeState({0, 0, 0, 1});
  EXPECT_NEAR(p.model.reward(heldAtTableBoxThere, place), 10 - w.robot.placeCost, 1e-12);
  EXPECT_NEAR(p.model.transition[place].coeff(heldAtTableBoxThere, p.encodeState({0, 0, 0, 2})), 1.0, 1e-12);
}

TEST(Compiler, TaskModelHandsOffWhereTheTargetMayBeOutside) {
  // The box may be in the hall, outside the kitchen: the kitchen's model lets
  // the robot leave with a cup grasped here, at the value of delivering it
  // two steps later; a cup brought in earns nothing by leaving.
  auto w = taskHouse();
  w.discount = 0.9;
  compile::Compiler c(w, exact());
  world::Partition kitchen{"kitchen", {0, 1}, {}};
  ASSERT_TRUE(compile::taskHandoff(w, kitchen));
  auto p = c.compilePartition(kitchen);
  ASSERT_TRUE(p.handoff);
  EXPECT_NO_THROW(p.model.validate());
  EXPECT_EQ(p.factorSizes.back(), 5);  // empty, holding, delivered, brought, carried_out
  EXPECT_EQ(p.gripperBrought(), 3);
  EXPECT_EQ(compile::partitionSize(w, kitchen).states, static_cast<size_t>(p.model.numStates()));
  const int place = 5, carryOut = 6;
  ASSERT_EQ(p.model.actionNames.at(carryOut), "carry_out_cup");
  EXPECT_EQ(p.actions.at(carryOut).kind, compile::DomainAction::Kind::CarryOut);
  // robot at the table, the cup in hand, the box none (in the hall)
  const int heldBoxOut = p.encodeState({0, 0, 2, 1});
  EXPECT_NEAR(p.model.reward(heldBoxOut, carryOut), 0.9 * 0.9 * 10, 1e-12);
  EXPECT_NEAR(p.model.transition[carryOut].coeff(heldBoxOut, p.encodeState({0, 0, 2, 4})), 1.0, 1e-12);
  EXPECT_NEAR(p.model.reward(p.encodeState({0, 0, 2, 3}), carryOut), 0.0, 1e-12) << "brought in";
  EXPECT_NEAR(p.model.reward(p.encodeState({0, 0, 1, 1}), carryOut), 0.0, 1e-12) << "the box is here";
  EXPECT_NEAR(p.model.reward(p.encodeState({0, 0, 2, 4}), carryOut), 0.0, 1e-12) << "once only";
  // a cup brought in is delivered beside the box as one grasped here
  const int broughtAtBox = p.encodeState({1, 0, 1, 3});
  EXPECT_NEAR(p.model.reward(broughtAtBox, place), 10 - w.robot.placeCost, 1e-12);
  EXPECT_NEAR(p.model.transition[place].coeff(broughtAtBox, p.encodeState({1, 1, 1, 2})), 1.0, 1e-12);
  // entering with the cup projects onto `brought`
  const auto b = p.projectBelief(w, compile::GlobalBelief::initial(w), 0, true);
  for (int s = 0; s < b.size(); ++s) {
    if (b[s] > 0) {
      EXPECT_EQ(p.decodeState(s).back(), 3) << s;
    }
  }

  // the whole house holds every placement of the box: no hand-off, as before
  world::Partition all{"all", {0, 1, 2}, {}};
  EXPECT_FALSE(compile::taskHandoff(w, all));
  auto q = c.compilePartition(all);
  EXPECT_FALSE(q.handoff);
  EXPECT_EQ(q.factorSizes.back(), 3);
  EXPECT_EQ(q.model.numActions(), 3 + 2 + 2);  // moves, perceive, doNothing, grasp, place
  EXPECT_EQ(compile::partitionSize(w, all).states, static_cast<size_t>(q.model.numStates()));
}

TEST(Compiler, FailedTriesCostWhatTheRobotBlockSays) {
  auto w = taskHouse();
  w.robot.failedGraspCost = 0.5;
  w.robot.failedPlaceCost = 1.0;
  compile::Compiler c(w, exact());
  auto p = c.compilePartition({"kitchen", {0, 1}, {}});
  const int grasp = 4, place = 5;
  EXPECT_NEAR(p.model.reward(p.encodeState({0, 0, 1, 0}), grasp), -w.robot.graspCost, 1e-12) << "the cup is here";
  EXPECT_NEAR(p.model.reward(p.encodeState({0, 1, 1, 0}), grasp), -w.robot.graspCost - 0.5, 1e-12) << "it is not";
  EXPECT_NEAR(p.model.reward(p.encodeState({0, 0, 1, 1}), grasp), -w.robot.graspCost - 0.5, 1e-12) << "hand full";
  EXPECT_NEAR(p.model.reward(p.encodeState({1, 0, 1, 1}), place), 10 - w.robot.placeCost, 1e-12) << "delivers";
  EXPECT_NEAR(p.model.reward(p.encodeState({0, 0, 1, 1}), place), -w.robot.placeCost - 1.0, 1e-12) << "no box";
  EXPECT_NEAR(p.model.reward(p.encodeState({1, 0, 1, 0}), place), -w.robot.placeCost - 1.0, 1e-12) << "empty hand";
}

TEST(Compiler, EveryPlacementInExactlyOnePartition) {
  auto w = smallHouse();
  w.partitions = {{"a", {0, 1}, {}}, {"b", {1, 2}, {}}};
  EXPECT_THROW(compile::makePartitions(w), ModelError);
  w.partitions = {{"a", {0, 1}, {}}, {"b", {2}, {}}};
  EXPECT_EQ(compile::makePartitions(w).size(), 2u);
}

TEST(Compiler, AnOverridingPartitionerTakesTheGivenValues) {
  auto w = smallHouse();
  w.partitions = {{"all", {0, 1, 2}, {}}};
  EXPECT_EQ(compile::makePartitions(w).size(), 1u) << "the world's own";
  // a run config's [partitioner] name = "cluster", max_placements = 1
  ParamSet values;
  values.set("max_placements", ParamValue(int64_t{1}));
  const auto parts = compile::makePartitions(w, "cluster", values);
  EXPECT_EQ(parts.size(), 3u) << "one placement each";
  for (const auto& p : parts) EXPECT_EQ(p.placements.size(), 1u) << p.name;
  EXPECT_LT(compile::makePartitions(w, "cluster").size(), 3u) << "without the value, the plugin's default";
}

TEST(Compiler, StopValueIsTheDiscountedBestCommitOfDoingNothing) {
  auto w = smallHouse();
  w.discount = 0.9;
  compile::Compiler c(w, exact());
  world::Partition kitchen{"kitchen", {0, 1}, {}};
  auto p = c.compilePartition(kitchen);
  ASSERT_GE(p.doNothingAction(), 0);
  EXPECT_EQ(p.actions[static_cast<size_t>(p.doNothingAction())].kind, compile::DomainAction::Kind::DoNothing);
  // uniform over three placements: no value reaches beta, nothing to commit, stopping is worth 0
  const auto uniform = p.projectBelief(w, compile::GlobalBelief::initial(w), 0);
  EXPECT_NEAR(p.stopValue(uniform), 0.0, 1e-12);
  // the cup surely on the table, the box surely in the hall: both commits pay R_c every step
  compile::GlobalBelief known = compile::GlobalBelief::initial(w);
  known.perObject[0] = {1.0, 0.0, 0.0};
  known.perObject[1] = {0.0, 0.0, 1.0};
  const auto b = p.projectBelief(w, known, 0);
  EXPECT_NEAR(p.stopValue(b), 2 * w.objective.commitReward / (1 - 0.9), 1e-9);
  // at 0.95 the commit pays 0.95 R_c - 0.05 R_i with R_i = 9 R_c
  known.perObject[0] = {0.95, 0.05, 0.0};
  known.perObject[1] = {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double rc = w.objective.commitReward;
  EXPECT_NEAR(p.stopValue(p.projectBelief(w, known, 0)), (0.95 * rc - 0.05 * 9 * rc) / (1 - 0.9), 1e-9);
}

TEST(Compiler, HeldObjectEntersAPartitionWithTheRobot) {
  auto w = taskHouse();
  compile::Compiler c(w, exact());
  world::Partition kitchen{"kitchen", {0, 1}, {}};
  auto p = c.compilePartition(kitchen);
  compile::GlobalBelief belief = compile::GlobalBelief::initial(w);
  belief.perObject[0] = {0.0, 0.0, 1.0};  // the knowledge layer last saw the cup with the robot in the hall
  // entering at the cabinet holding the cup: the cup is at the cabinet, gripper holding
  const auto b = p.projectBelief(w, belief, 1, true);
  const auto cup = p.objectMarginal(b, 0);
  EXPECT_NEAR(cup[1], 1.0, 1e-12) << "the held cup travels with the robot";
  for (int s = 0; s < b.size(); ++s)
    if (b[s] > 0) {
      EXPECT_EQ(p.decodeState(s).back(), p.gripperBrought()) << "gripper holding what it brought in";
    }
  // not holding: the same belief keeps the cup outside (none)
  EXPECT_NEAR(p.objectMarginal(p.projectBelief(w, belief, 1, false), 0).back(), 1.0, 1e-12);
}

TEST(Compiler, APartitionTooLargeToBuildIsRefusedBeforeAnyInference) {
  // one room of 40 placements and 6 objects: 40 x 41^6 joint states
  world::WorldModel w = smallHouse();
  w.placements.clear();
  for (int i = 0; i < 40; ++i)
    w.placements.push_back({"p" + std::to_string(i), 0, {static_cast<double>(i % 10), static_cast<double>(i / 10)}, {}});
  w.connections.clear();
  world::Object base = w.objects[0];
  w.objects.clear();
  for (int k = 0; k < 6; ++k) {
    world::Object o = base;
    o.name = "o" + std::to_string(k);
    o.placements.clear();
    for (int i = 0; i < 40; ++i) o.placements.push_back(i);
    w.objects.push_back(o);
  }
  compile::Compiler c(w, exact());
  world::Partition all{"hall", {}, {}};
  for (int i = 0; i < 40; ++i) all.placements.push_back(i);
  try {
    c.compilePartition(all);
    ADD_FAILURE() << "compiled";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("partition 'hall' has more than 2000000 joint states (40 x 41 x 41"),
              std::string::npos)
        << e.what();
    // the remedy for a plugin's partitions too (audit T: only the DSL's was named)
    EXPECT_NE(std::string(e.what()).find("a partitioner plugin's by its parameters, e.g. cluster's max_states"),
              std::string::npos)
        << e.what();
  }
}
