// The simulated house: schedule, navigation, the true camera (with E), the
// gripper, and state save/restore.

#include <gtest/gtest.h>

#include <cmath>

#include "semap/core/error.hpp"
#include "semap/sim/houses.hpp"
#include "semap/sim/simulator.hpp"

namespace {

using namespace semap;

world::Scenario staticScenario(const world::WorldModel& w) {
  world::Scenario s;
  s.name = "test";
  s.initialPlacement = {w.findPlacement("dining_table"), w.findPlacement("kitchen_table"),
                        w.findPlacement("coffee_table")};
  s.steps = 100;
  return s;
}

TEST(Houses, PaperApartmentHasTable1sPlacements) {
  const auto w = sim::paperApartment();
  EXPECT_EQ(w.placements.size(), 8u);
  EXPECT_EQ(w.rooms.size(), 4u);
  EXPECT_EQ(w.partitions.size(), 4u);
  EXPECT_EQ(w.placementsIn(w.findRoom("living_room")).size(), 3u);
  EXPECT_EQ(w.placementsIn(w.findRoom("dining_room")).size(), 1u);
  for (size_t a = 0; a < w.placements.size(); ++a)
    for (size_t b = 0; b < w.placements.size(); ++b)
      EXPECT_TRUE(std::isfinite(w.travelDistance(static_cast<int>(a), static_cast<int>(b))));
  const auto carry = sim::paperApartment(sim::ApartmentLayout::CarryTask);
  EXPECT_EQ(carry.placements.size(), 5u);
  EXPECT_EQ(carry.objects.size(), 2u);
  EXPECT_EQ(carry.objective.kind, world::Objective::Kind::Task);
}

TEST(Houses, GeneratedHousesAreConnected) {
  for (int rooms : {4, 8, 16}) {
    const auto w = sim::generatedHouse(rooms, 2, 3);
    EXPECT_EQ(static_cast<int>(w.rooms.size()), rooms);
    EXPECT_EQ(w.partitions.size(), w.rooms.size());
    for (size_t b = 0; b < w.placements.size(); ++b)
      EXPECT_TRUE(std::isfinite(w.travelDistance(0, static_cast<int>(b)))) << rooms << " rooms";
  }
  EXPECT_THROW(sim::generatedHouse(0), Error);
}

TEST(Simulator, FollowsTheScheduleAndNavigatesDeterministically) {
  const auto w = sim::paperApartment();
  auto s = staticScenario(w);
  s.moves.push_back({5, 0, w.findPlacement("night_stand"), {}});
  sim::Simulator simulator(w, s, Seeder(1));
  EXPECT_EQ(simulator.truePlacement(0), w.findPlacement("dining_table"));
  for (int k = 0; k < 5; ++k) simulator.tick();
  EXPECT_EQ(simulator.step(), 5);
  EXPECT_EQ(simulator.truePlacement(0), w.findPlacement("night_stand"));
  simulator.moveRobot(w.findPlacement("bed"));
  EXPECT_EQ(simulator.robotPlacement(), w.findPlacement("bed"));
  EXPECT_THROW(simulator.moveRobot(99), Error);
}

TEST(Simulator, CameraFrequencyMatchesTheTrueSensorAndEScalesErrors) {
  const auto w = sim::paperApartment();
  auto s = staticScenario(w);
  sim::Simulator simulator(w, s, Seeder(2));
  simulator.moveRobot(w.findPlacement("coffee_table"));  // pringles are here
  const double p = simulator.trueDetectionProbability(2);
  EXPECT_NEAR(p, w.sensor.probabilityYes(0, w.objects[2].volumeLitres), 1e-12);
  int yes = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) yes += simulator.camera(2);
  EXPECT_NEAR(yes / double(n), p, 4 * std::sqrt(p * (1 - p) / n));
  // far away: only false positives
  const double fp = simulator.trueDetectionProbability(1);  // cocacola on the kitchen table
  EXPECT_NEAR(fp, w.sensor.falsePositive, 1e-12);

  auto worse = s;
  worse.sensorErrorFactor = 2;
  sim::Simulator noisy(w, worse, Seeder(2));
  noisy.moveRobot(w.findPlacement("coffee_table"));
  const double miss = 1 - w.sensor.detection(0, w.objects[2].volumeLitres);
  EXPECT_NEAR(1 - noisy.trueDetectionProbability(2), std::min(1.0, 2 * miss) * (1 - std::min(1.0, 2 * fp)), 1e-12)
      << "the detector misses twice as often, false positives come twice as often";
  EXPECT_NEAR(noisy.trueDetectionProbability(1), std::min(1.0, 2 * fp), 1e-12) << "false positives x E";
}

TEST(Simulator, AWorseSensorNeverSeesAnObjectInRangeLessOftenThanNoObject) {
  // Scaling the combined 1 - p(yes) by E gave p(yes) = 0 for a mug at the
  // neighbouring placement (2.1 m) once E >= 1.3, below the false-positive
  // rate E * fp of an empty view.
  const auto w = sim::paperApartment();
  for (double e : {1.0, 1.25, 1.5, 2.0, 3.0, 10.0}) {
    const double absent = w.sensor.probabilityYesAbsent(e);
    EXPECT_NEAR(absent, std::min(1.0, e * w.sensor.falsePositive), 1e-15);
    double previous = 1.0;
    for (double d = 0; d <= w.sensor.range; d += 0.1) {
      const double yes = w.sensor.probabilityYes(d, 0.35, e);
      EXPECT_GE(yes, absent - 1e-15) << "E=" << e << " d=" << d;
      EXPECT_LE(yes, previous + 1e-15) << "farther must not be likelier, E=" << e << " d=" << d;
      previous = yes;
    }
  }
  // A miss rate above 1/E saturates: the detector never fires, false positives remain.
  const double d = 2.1;
  ASSERT_GT(1 - w.sensor.detection(d, 0.35), 1 / 1.5);
  EXPECT_NEAR(w.sensor.probabilityYes(d, 0.35, 1.5), w.sensor.probabilityYesAbsent(1.5), 1e-15);
}

TEST(Simulator, GraspAndPlaceCarryTheObject) {
  const auto w = sim::paperApartment(sim::ApartmentLayout::CarryTask);
  world::Scenario s;
  s.initialPlacement = {w.findPlacement("sideboard"), w.findPlacement("dining_table")};
  sim::Simulator simulator(w, s, Seeder(3));
  EXPECT_FALSE(simulator.grasp(0)) << "the cocacola is not where the robot is";
  simulator.moveRobot(w.findPlacement("sideboard"));
  EXPECT_TRUE(simulator.grasp(0));
  EXPECT_EQ(simulator.held(), 0);
  EXPECT_FALSE(simulator.grasp(1)) << "the gripper is full";
  simulator.moveRobot(w.findPlacement("dining_table"));
  EXPECT_EQ(simulator.truePlacement(0), w.findPlacement("dining_table")) << "a held object goes with the robot";
  EXPECT_FALSE(simulator.taskComplete(0, 1)) << "not while it is still held";
  simulator.moveRobot(w.findPlacement("kitchen_table"));
  EXPECT_FALSE(simulator.place(1)) << "the pringles are not here: the robot keeps the can";
  EXPECT_EQ(simulator.held(), 0);
  simulator.moveRobot(w.findPlacement("dining_table"));
  EXPECT_TRUE(simulator.place(1));
  EXPECT_TRUE(simulator.taskComplete(0, 1));
  EXPECT_FALSE(simulator.place());
}

TEST(Simulator, NothingIsPutDownWhereItCannotBe) {
  auto w = sim::paperApartment(sim::ApartmentLayout::CarryTask);
  const int sideboard = w.findPlacement("sideboard"), dining = w.findPlacement("dining_table");
  w.objects[0].placements = {sideboard};  // the can fits only on the sideboard
  world::Scenario s;
  s.initialPlacement = {sideboard, dining};
  sim::Simulator simulator(w, s, Seeder(3));
  simulator.moveRobot(sideboard);
  ASSERT_TRUE(simulator.grasp(0));
  simulator.moveRobot(dining);
  EXPECT_FALSE(simulator.place(1)) << "beside the pringles, but the can may not be at the dining table";
  EXPECT_FALSE(simulator.place()) << "nor put down anywhere there";
  EXPECT_EQ(simulator.held(), 0);
  simulator.moveRobot(sideboard);
  EXPECT_TRUE(simulator.place());
  EXPECT_EQ(simulator.truePlacement(0), sideboard);
}

TEST(Simulator, RestoringAStateReplaysTheSameCameraAnswers) {
  const auto w = sim::paperApartment();
  const auto s = staticScenario(w);
  sim::Simulator a(w, s, Seeder(9));
  a.moveRobot(w.findPlacement("coffee_table"));
  for (int k = 0; k < 17; ++k) a.camera(2);
  const auto saved = a.state();
  std::vector<bool> first;
  for (int k = 0; k < 50; ++k) first.push_back(a.camera(2));
  sim::Simulator b(w, s, Seeder(12345));
  b.restore(saved);
  EXPECT_EQ(b.robotPlacement(), w.findPlacement("coffee_table"));
  for (int k = 0; k < 50; ++k) EXPECT_EQ(b.camera(2), first[k]) << k;
  auto bad = saved;
  bad.rngState = "garbage";
  EXPECT_THROW(b.restore(bad), InputError);
}

TEST(Simulator, RejectsABadScenario) {
  const auto w = sim::paperApartment();
  world::Scenario s;
  s.initialPlacement = {0, 1};
  EXPECT_THROW(sim::Simulator(w, s, Seeder(1)), InputError);
  s.initialPlacement = {0, 1, 42};
  EXPECT_THROW(sim::Simulator(w, s, Seeder(1)), InputError);
}

}  // namespace
