// Good world files parse to the expected WorldModel.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "semap/dsl/loader.hpp"
#include "semap/logic/engine.hpp"

namespace {

using semap::DiagnosticSink;
using semap::dsl::loadWorld;
using semap::dsl::loadWorldFromString;
using semap::world::WorldModel;

const std::string kApartment = std::string(SEMAP_SOURCE_DIR) + "/examples/apartment/";

WorldModel loadOk(const std::string& path, const semap::dsl::LoadOptions& options = {}) {
  DiagnosticSink sink;
  WorldModel w = loadWorld(path, sink, options);
  EXPECT_FALSE(sink.hasErrors()) << sink.renderToString();
  return w;
}

WorldModel parseOk(const std::string& text, DiagnosticSink* out = nullptr) {
  DiagnosticSink sink;
  WorldModel w = loadWorldFromString(text, "inline.world", sink);
  EXPECT_FALSE(sink.hasErrors()) << sink.renderToString();
  if (out) *out = sink;
  return w;
}

std::vector<std::string> placementNames(const WorldModel& w, const std::vector<int>& idx) {
  std::vector<std::string> out;
  for (int i : idx) out.push_back(w.placements.at(i).name);
  return out;
}

TEST(DslApartment, StaticHasTableOnesPlacementsAndTheScenario) {
  WorldModel w = loadOk(kApartment + "static.world");
  EXPECT_EQ(w.name, "apartment");
  ASSERT_EQ(w.rooms.size(), 4u);
  ASSERT_EQ(w.placements.size(), 8u);
  EXPECT_EQ(placementNames(w, w.placementsIn(w.findRoom("kitchen"))),
            (std::vector<std::string>{"kitchen_table", "kitchen_cabinet"}));
  EXPECT_EQ(placementNames(w, w.placementsIn(w.findRoom("living_room"))),
            (std::vector<std::string>{"coffee_table", "sideboard", "bookshelf"}));
  EXPECT_EQ(placementNames(w, w.placementsIn(w.findRoom("dining_room"))), (std::vector<std::string>{"dining_table"}));
  EXPECT_EQ(placementNames(w, w.placementsIn(w.findRoom("bedroom"))), (std::vector<std::string>{"bed", "night_stand"}));
  EXPECT_EQ(w.connections.size(), 3u);
  ASSERT_EQ(w.objects.size(), 3u);
  EXPECT_DOUBLE_EQ(w.objects[w.findObject("cocacola")].volumeLitres, 0.33);
  EXPECT_EQ(w.objects[w.findObject("mug_gray")].kind, "mug");
  for (const auto& o : w.objects) {
    EXPECT_EQ(o.placements.size(), 8u);  // uniform over the 8 placements: Hellinger 0.8 at start
    EXPECT_TRUE(o.prior.empty());
  }
  EXPECT_EQ(w.robot.startPlacement, w.findPlacement("coffee_table"));
  EXPECT_DOUBLE_EQ(w.robot.moveCostPerMetre, 0.05);
  EXPECT_FALSE(w.robot.hasGripper);
  EXPECT_DOUBLE_EQ(w.sensor.maxDetection, 0.95);
  EXPECT_DOUBLE_EQ(w.sensor.referenceVolume, 0.1);
  EXPECT_DOUBLE_EQ(w.belief.decayRate, 0.01);
  EXPECT_DOUBLE_EQ(w.discount, 0.95);
  EXPECT_EQ(w.objective.kind, semap::world::Objective::Kind::InformationGain);
  EXPECT_DOUBLE_EQ(w.objective.beta, 0.9);
  EXPECT_DOUBLE_EQ(w.objective.commitReward, 0.19);
  EXPECT_EQ(w.partitioner, "rooms");
  EXPECT_TRUE(w.partitions.empty());
  ASSERT_EQ(w.knowledge.size(), 1u);
  EXPECT_NE(w.knowledge[0].text.find("kind_of(cocacola, can)."), std::string::npos);
  EXPECT_NE(w.knowledge[0].location.file.find("equipment.world"), std::string::npos);
  ASSERT_TRUE(w.scenario.has_value());
  EXPECT_EQ(w.scenario->name, "static");
  EXPECT_EQ(w.scenario->steps, 200);
  EXPECT_TRUE(w.scenario->moves.empty());
  EXPECT_EQ(w.scenario->initialPlacement[w.findObject("mug_gray")], w.findPlacement("dining_table"));
  EXPECT_EQ(w.scenario->initialPlacement[w.findObject("cocacola")], w.findPlacement("kitchen_table"));
  EXPECT_EQ(w.scenario->initialPlacement[w.findObject("pringles")], w.findPlacement("coffee_table"));
  ASSERT_EQ(w.files.size(), 4u);  // static, layout, equipment, house
  EXPECT_NE(w.files[0].find("static.world"), std::string::npos);
}

TEST(DslApartment, TravelDistancesGoThroughDoors) {
  WorldModel w = loadOk(kApartment + "house.world");
  auto d = [&](const char* a, const char* b) { return w.travelDistance(w.findPlacement(a), w.findPlacement(b)); };
  EXPECT_NEAR(d("kitchen_table", "kitchen_cabinet"), std::hypot(1.5, 1.5), 1e-9);
  // kitchen_table (2,2) -> door (4,1.5) -> coffee_table (7,2.5)
  EXPECT_NEAR(d("kitchen_table", "coffee_table"), std::hypot(2, 0.5) + std::hypot(3, 1), 1e-9);
  // dining_table (2,6.5) -> (2,4) -> (4,1.5) -> (7,5) -> bed (8,7.5)
  EXPECT_NEAR(d("dining_table", "bed"), 2.5 + std::hypot(2, 2.5) + std::hypot(3, 3.5) + std::hypot(1, 2.5), 1e-9);
  EXPECT_NEAR(d("bed", "dining_table"), d("dining_table", "bed"), 1e-12);
  EXPECT_EQ(d("sideboard", "sideboard"), 0.0);
  EXPECT_TRUE(std::isinf(w.travelDistance(0, 99)));
  // every pair at once (one Dijkstra per placement) is every pair's own, to the bit
  const auto all = w.travelDistances();
  const size_t n = w.placements.size();
  ASSERT_EQ(all.size(), n * n);
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b)
      EXPECT_EQ(all[a * n + b], w.travelDistance(static_cast<int>(a), static_cast<int>(b))) << a << " " << b;
}

TEST(DslApartment, DynamicFollowsTableTwo) {
  WorldModel w = loadOk(kApartment + "dynamic.world");
  ASSERT_TRUE(w.scenario);
  const auto& s = *w.scenario;
  EXPECT_EQ(s.steps, 260);
  ASSERT_EQ(s.moves.size(), 4u);
  int mug = w.findObject("mug_gray"), coke = w.findObject("cocacola"), pringles = w.findObject("pringles");
  auto at = [&](int o, int step) { return w.placements[s.placementAt(o, step)].name; };
  EXPECT_EQ(at(mug, 0), "dining_table");
  EXPECT_EQ(at(mug, 75), "dining_table");
  EXPECT_EQ(at(mug, 76), "night_stand");
  EXPECT_EQ(at(pringles, 120), "coffee_table");
  EXPECT_EQ(at(pringles, 121), "bookshelf");
  EXPECT_EQ(at(mug, 175), "night_stand");
  EXPECT_EQ(at(mug, 176), "kitchen_cabinet");
  EXPECT_EQ(at(pringles, 176), "kitchen_table");
  EXPECT_EQ(at(coke, 259), "kitchen_table");
  for (size_t i = 1; i < s.moves.size(); ++i) EXPECT_LE(s.moves[i - 1].step, s.moves[i].step);
}

TEST(DslApartment, RobustnessScenariosAndErrorFactor) {
  WorldModel w = loadOk(kApartment + "robustness.world");
  ASSERT_EQ(w.scenarios.size(), 2u);
  EXPECT_EQ(w.scenario->name, "fig4e");
  EXPECT_EQ(w.placements[w.scenario->initialPlacement[w.findObject("mug_gray")]].name, "bed");
  semap::dsl::LoadOptions options;
  options.scenario = "fig4f";
  options.sensorErrorFactor = 2.0;
  WorldModel f = loadOk(kApartment + "robustness.world", options);
  EXPECT_EQ(f.scenario->name, "fig4f");
  EXPECT_DOUBLE_EQ(f.scenario->sensorErrorFactor, 2.0);
  EXPECT_EQ(f.placements[f.scenario->initialPlacement[f.findObject("pringles")]].name, "sideboard");

  DiagnosticSink sink;
  options.scenario = "fig4x";
  loadWorld(kApartment + "robustness.world", sink, options);
  ASSERT_TRUE(sink.hasErrors());
  EXPECT_NE(sink.renderToString().find("no scenario 'fig4x'"), std::string::npos);
}

TEST(DslApartment, CarryTaskHasTableThreesPlacements) {
  WorldModel w = loadOk(kApartment + "carry_g.world");
  ASSERT_EQ(w.placements.size(), 5u);
  EXPECT_EQ(w.findPlacement("bookshelf"), -1);
  EXPECT_TRUE(w.placementsIn(w.findRoom("bedroom")).empty());
  EXPECT_EQ(w.objective.kind, semap::world::Objective::Kind::Task);
  EXPECT_EQ(w.objective.carried, w.findObject("cocacola"));
  EXPECT_EQ(w.objective.target, w.findObject("pringles"));
  EXPECT_EQ(w.objective.relation, "next_to");
  EXPECT_DOUBLE_EQ(w.objective.taskReward, 10);
  EXPECT_TRUE(w.robot.hasGripper);
  EXPECT_DOUBLE_EQ(w.robot.graspCost, 0.1);
  EXPECT_DOUBLE_EQ(w.robot.moveCostPerMetre, 0.05);  // from equipment.world, refined not replaced
  EXPECT_EQ(w.placements[w.scenario->initialPlacement[w.findObject("cocacola")]].name, "sideboard");

  WorldModel both = loadOk(kApartment + "carry.world");
  ASSERT_EQ(both.scenarios.size(), 2u);
  EXPECT_EQ(both.scenario->name, "fig4g");
  EXPECT_EQ(both.scenarios[1].name, "fig4h");
  EXPECT_EQ(both.files.size(), 6u);  // carry_house.world (a diamond) read once
  EXPECT_EQ(both.placements.size(), 5u);
}

TEST(DslLanguage, RoomBlocksPassagesUnitsAndPriors) {
  WorldModel w = parseOk(R"(
    world flat   # a comment
    room hall { placement hook at (0, 0) placement shelf at (200 cm, 0) }
    room study {
      placement desk at (5, 0)
    }
    /* a passage without a point joins the closest placements */
    passage hall -- study
    placement lamp in study at (7000 mm, 0)
    object pen kind pen volume 20 ml only in study
    object book volume 1.2 l only at shelf, desk
    object hat kind hat volume 0.5 l
    robot r2 { start at desk  move cost 0.2 per metre  perceive cost 0.3 }
    sensor { detection 80 %  false positive 0.1  range 250 cm  falloff 0.5 per m  reference volume 0.5 l }
    belief { decay 0.02 per step  prior hat: hook 0.5, shelf 0.25 }
    discount 0.9
    objective information gain threshold 0.8 commit reward 2
  )");
  ASSERT_EQ(w.placements.size(), 4u);
  EXPECT_DOUBLE_EQ(w.placements[w.findPlacement("shelf")].position.x, 2.0);
  EXPECT_DOUBLE_EQ(w.placements[w.findPlacement("lamp")].position.x, 7.0);
  ASSERT_EQ(w.connections.size(), 1u);
  EXPECT_EQ(w.connections[0].kind, "passage");
  EXPECT_DOUBLE_EQ(w.connections[0].distance, 3.0);  // shelf (2,0) to desk (5,0)
  EXPECT_NEAR(w.travelDistance(w.findPlacement("hook"), w.findPlacement("lamp")), 7.0, 1e-12);
  const auto& pen = w.objects[w.findObject("pen")];
  EXPECT_DOUBLE_EQ(pen.volumeLitres, 0.02);
  EXPECT_EQ(placementNames(w, pen.placements), (std::vector<std::string>{"desk", "lamp"}));
  const auto& book = w.objects[w.findObject("book")];
  EXPECT_EQ(book.kind, "book");  // the name when no kind is given
  EXPECT_EQ(placementNames(w, book.placements), (std::vector<std::string>{"shelf", "desk"}));
  const auto& hat = w.objects[w.findObject("hat")];
  ASSERT_EQ(hat.prior.size(), 4u);  // hook, shelf, desk, lamp
  EXPECT_DOUBLE_EQ(hat.prior[0], 0.5);
  EXPECT_DOUBLE_EQ(hat.prior[1], 0.25);
  EXPECT_DOUBLE_EQ(hat.prior[2], 0.125);  // the rest shared by the unlisted
  EXPECT_DOUBLE_EQ(hat.prior[3], 0.125);
  EXPECT_EQ(w.robot.name, "r2");
  EXPECT_EQ(w.robot.startPlacement, w.findPlacement("desk"));
  EXPECT_DOUBLE_EQ(w.robot.moveCostPerMetre, 0.2);
  EXPECT_DOUBLE_EQ(w.sensor.maxDetection, 0.8);
  EXPECT_DOUBLE_EQ(w.sensor.range, 2.5);
  EXPECT_DOUBLE_EQ(w.belief.decayRate, 0.02);
  EXPECT_DOUBLE_EQ(w.discount, 0.9);
  EXPECT_DOUBLE_EQ(w.objective.beta, 0.8);
  EXPECT_DOUBLE_EQ(w.objective.commitReward, 2);
  EXPECT_FALSE(w.scenario);
}

TEST(DslLanguage, ExplicitPartitionsAndPartitionerParameters) {
  const std::string house = R"(
    room a { placement p1 at (0,0) placement p2 at (1,0) }
    room b { placement p3 at (3,0) }
    door a -- b at (2, 0) length 0.5 m
    object x volume 1 l
  )";
  WorldModel w = parseOk(house + "partition left { p1 } partition right { p2, p3 }");
  ASSERT_EQ(w.partitions.size(), 2u);
  EXPECT_EQ(w.partitions[1].name, "right");
  EXPECT_EQ(placementNames(w, w.partitions[1].placements), (std::vector<std::string>{"p2", "p3"}));
  EXPECT_NEAR(w.travelDistance(1, 2), 1.0 + 0.5 + 1.0, 1e-12);  // through the door's 0.5 m passage
  WorldModel c = parseOk(house + "partitions by cluster with max_placements = 2, linkage = single");
  EXPECT_EQ(c.partitioner, "cluster");
  EXPECT_EQ(c.partitionerParameters.at("max_placements"), "2");
  EXPECT_EQ(c.partitionerParameters.at("linkage"), "single");
}

TEST(DslLanguage, TaskObjectiveAndScenarioSettings) {
  WorldModel w = parseOk(R"(
    room a { placement p1 at (0,0) placement p2 at (1,0) }
    object x volume 1 l
    object y volume 1 l
    robot { gripper grasp cost 0.3 place cost 0.4 failed grasp cost 0.5 failed place cost 1 }
    task carry x next_to y reward 5
    scenario s { initially x at p1, y at p2  steps 10  seed 42  error factor 1.5
                 at step 3 move x to p2 }
  )");
  EXPECT_EQ(w.objective.kind, semap::world::Objective::Kind::Task);
  EXPECT_DOUBLE_EQ(w.objective.taskReward, 5);
  EXPECT_DOUBLE_EQ(w.robot.placeCost, 0.4);
  EXPECT_DOUBLE_EQ(w.robot.failedGraspCost, 0.5);
  EXPECT_DOUBLE_EQ(w.robot.failedPlaceCost, 1.0);
  ASSERT_TRUE(w.scenario);
  EXPECT_EQ(w.scenario->seed, 42u);
  EXPECT_TRUE(w.scenario->seedGiven);
  EXPECT_DOUBLE_EQ(w.scenario->sensorErrorFactor, 1.5);
  EXPECT_EQ(w.scenario->placementAt(0, 2), 0);
  EXPECT_EQ(w.scenario->placementAt(0, 3), 1);
}

TEST(DslLanguage, FailedTryCostsAreRobotSettingsThatNeedAGripper) {
  EXPECT_DOUBLE_EQ(parseOk("room a { placement p at (0,0) } object x robot { gripper }").robot.failedPlaceCost, 0.0)
      << "a failed try costs nothing extra unless the world says so";
  DiagnosticSink sink;
  WorldModel w = parseOk("room a { placement p at (0,0) } object x volume 1 l robot { failed place cost 2 }", &sink);
  EXPECT_DOUBLE_EQ(w.robot.failedPlaceCost, 2.0);
  ASSERT_EQ(sink.diagnostics().size(), 1u);
  EXPECT_EQ(sink.diagnostics()[0].severity, semap::Severity::Warning);
  EXPECT_NE(sink.diagnostics()[0].message.find("no gripper"), std::string::npos) << sink.diagnostics()[0].message;
}

TEST(DslLanguage, WarningsDoNotFail) {
  DiagnosticSink sink;
  WorldModel w = parseOk("room a { placement p at (0,0) } object x", &sink);
  EXPECT_DOUBLE_EQ(w.objects[0].volumeLitres, 1.0);
  ASSERT_EQ(sink.diagnostics().size(), 1u);
  EXPECT_EQ(sink.diagnostics()[0].severity, semap::Severity::Warning);
}

TEST(DslLanguage, MissingFileIsADiagnosticNotAThrow) {
  DiagnosticSink sink;
  loadWorld("/nonexistent/house.world", sink);
  ASSERT_EQ(sink.errorCount(), 1u);
  EXPECT_NE(sink.renderToString().find("/nonexistent/house.world: error: no such file"), std::string::npos);
  EXPECT_THROW(semap::dsl::loadWorldOrThrow("/nonexistent/house.world"), semap::InputError);
}

TEST(DslLanguage, GarbageNeverCrashes) {
  // random-ish inputs: the loader reports and returns, whatever it is given
  const std::vector<std::string> inputs = {"", "{", "}", "room", "room a {", "((((", "knowledge {", "\"", "/*",
                                           "door -- --", "object x only at", "scenario s { at step }",
                                           "placement p in at (1,)", "room a room a room a", "\x01\x02\xff",
                                           "robot { start at }", "partitions by with = ,", "task carry"};
  for (const auto& text : inputs) {
    DiagnosticSink sink;
    EXPECT_NO_THROW(loadWorldFromString(text, "garbage.world", sink)) << text;
    if (!text.empty()) {
      EXPECT_TRUE(sink.hasErrors()) << "no error for: " << text;
    }
  }
}

TEST(WorldSensor, NoisyOrLawAndErrorFactor) {
  semap::world::SensorModel s;
  s.maxDetection = 0.9;
  s.distanceDecay = 0.5;
  s.referenceVolume = 1.0;
  s.falsePositive = 0.1;
  s.range = 3.0;
  double det = 0.9 * std::exp(-0.5 * 1.0) * (1 - std::exp(-2.0));
  EXPECT_NEAR(s.detection(1.0, 2.0), det, 1e-12);
  EXPECT_NEAR(s.probabilityYes(1.0, 2.0), 1 - (1 - det) * 0.9, 1e-12);
  EXPECT_GT(s.probabilityYes(0.0, 2.0), s.probabilityYes(2.0, 2.0));  // falls with distance
  EXPECT_GT(s.probabilityYes(1.0, 2.0), s.probabilityYes(1.0, 0.2));  // rises with volume
  EXPECT_DOUBLE_EQ(s.probabilityYes(3.5, 2.0), 0.1);                 // out of range: false positives only
  // E = 2: the detector misses twice as often (saturating at 1: it never
  // fires), false positives come twice as often
  const double det0 = s.detection(0.0, 2.0);
  ASSERT_LT(2 * (1 - det0), 1.0);
  EXPECT_NEAR(s.probabilityYes(0.0, 2.0, 2.0), 1 - 2 * (1 - det0) * (1 - 0.2), 1e-12);
  ASSERT_GT(2 * (1 - det), 1.0);
  EXPECT_NEAR(s.probabilityYes(1.0, 2.0, 2.0), 0.2, 1e-12) << "never below the false-positive rate";
  EXPECT_DOUBLE_EQ(s.probabilityYesAbsent(2.0), 0.2);
  EXPECT_DOUBLE_EQ(s.probabilityYesAbsent(20.0), 1.0);
}

TEST(DslImports, MissingImportHintWhenTheWorldPathHasNoFolder) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("semap_impmiss_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "equipment.world") << "robot { perceive cost 0.1 }\n";
  std::ofstream(dir / "impmiss.world") << "import \"equipmnt.world\"\n";
  const fs::path before = fs::current_path();
  fs::current_path(dir);
  DiagnosticSink sink;
  loadWorld("impmiss.world", sink);  // run from the file's folder: no folder in the path
  fs::current_path(before);
  fs::remove_all(dir);
  ASSERT_FALSE(sink.diagnostics().empty());
  EXPECT_EQ(sink.diagnostics()[0].hint, "did you mean 'equipment.world'?") << sink.renderToString();
}

// An import the system refuses to follow (a loop of symbolic links) says
// why, not "cannot find" with a hint naming the very file (audit R).
TEST(DslImports, AnImportThroughALoopOfSymbolicLinksSaysSo) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("semap_imploop_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::create_symlink("l2.world", dir / "l1.world");
  fs::create_symlink("l1.world", dir / "l2.world");
  std::ofstream(dir / "main.world") << "import \"l1.world\"\n";
  DiagnosticSink sink;
  loadWorld((dir / "main.world").string(), sink);
  fs::remove_all(dir);
  ASSERT_FALSE(sink.diagnostics().empty());
  EXPECT_EQ(sink.diagnostics()[0].message, "cannot read imported file \"l1.world\": Too many levels of symbolic links")
      << sink.renderToString();
  EXPECT_EQ(sink.diagnostics()[0].location.line, 1);
}

// 'initial uniform' is a setting an importing file overrides like any other:
// the importer's priors replace an imported 'initial uniform' for their
// objects, the importer's 'initial uniform' replaces the imported priors, and
// only in one file do the two contradict each other.
TEST(DslImports, AnImportingFilesPriorsAndInitialBeliefOverrideTheImportedOnes) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("semap_priors_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string house =
      "world flat\nroom kitchen { placement table at (1, 1)  placement shelf at (2, 1)  placement sink at (3, 1) }\n"
      "object mug kind mug volume 0.3 l\nobject cup kind mug volume 0.3 l\n";
  std::ofstream(dir / "uniform.world") << house << "belief { initial uniform }\n";
  std::ofstream(dir / "priors.world") << house << "belief { prior mug: table 0.8 }\n";
  std::ofstream(dir / "adds_prior.world") << "import \"uniform.world\"\nbelief { prior mug: shelf 0.6 }\n";
  std::ofstream(dir / "adds_uniform.world") << "import \"priors.world\"\nbelief { initial uniform }\n";
  std::ofstream(dir / "both.world") << house << "belief { initial uniform  prior mug: table 0.8 }\n";
  auto load = [&](const char* name, DiagnosticSink& sink) { return loadWorld((dir / name).string(), sink); };
  {
    DiagnosticSink sink;
    const auto w = load("adds_prior.world", sink);
    ASSERT_FALSE(sink.hasErrors()) << sink.renderToString();
    ASSERT_EQ(w.objects[0].prior.size(), 3u);
    EXPECT_DOUBLE_EQ(w.objects[0].prior[1], 0.6);
    EXPECT_DOUBLE_EQ(w.objects[0].prior[0], 0.2);
    EXPECT_TRUE(w.objects[1].prior.empty()) << "the cup stays uniform";
  }
  {
    DiagnosticSink sink;
    const auto w = load("adds_uniform.world", sink);
    ASSERT_FALSE(sink.hasErrors()) << sink.renderToString();
    EXPECT_TRUE(w.objects[0].prior.empty()) << "the importer's 'initial uniform' replaces the imported prior";
  }
  {
    DiagnosticSink sink;
    load("both.world", sink);
    EXPECT_NE(sink.renderToString().find("'initial uniform' contradicts the priors given in the same file"),
              std::string::npos)
        << sink.renderToString();
  }
  fs::remove_all(dir);
}

// Objects far smaller than the sensor's reference volume are hardly ever seen:
// check warns, naming each one and how often it is found at best.
TEST(DslLanguage, ObjectsTheCameraHardlySeesAreWarnedOf) {
  const std::string house =
      "world flat\nroom kitchen { placement table at (1, 1)  placement shelf at (2, 1) }\n"
      "object keys kind keys volume 50 ml\nobject box kind box volume 2 l\n";
  DiagnosticSink faint;
  loadWorldFromString(house, "faint.world", faint);
  ASSERT_FALSE(faint.hasErrors()) << faint.renderToString();
  const std::string text = faint.renderToString();
  EXPECT_NE(text.find("the camera finds 'keys' (0.05 l) at most 4 % of the time"), std::string::npos) << text;
  // the hint's volume is the one at which the keys reach 1/2: 0.05 / ln 2, two digits
  EXPECT_NE(text.find("e.g. 'sensor { reference volume 0.072 l }'"), std::string::npos) << text;
  EXPECT_EQ(text.find("'box'"), std::string::npos) << "a 2 l box is seen well with the 1 l default";
  DiagnosticSink scaled;
  loadWorldFromString(house + "sensor { reference volume 0.02 l }\n", "scaled.world", scaled);
  EXPECT_TRUE(scaled.diagnostics().empty()) << scaled.renderToString();
}

TEST(DslLanguage, ATasksThresholdAndCommitRewardAreWarnedOfAsWithoutEffect) {
  DiagnosticSink sink;
  loadWorldFromString(
      "world flat\nroom kitchen { placement table at (1, 1)  placement shelf at (2, 1) }\n"
      "sensor { reference volume 0.1 l }\nrobot { start at table  gripper }\n"
      "object can kind can volume 0.33 l\nobject box kind box volume 1 l\n"
      "objective task carry can next_to box\n  reward 10\n  threshold 0.9\n  commit reward 0.19\n",
      "task.world", sink);
  ASSERT_FALSE(sink.hasErrors()) << sink.renderToString();
  const std::string text = sink.renderToString();
  EXPECT_NE(text.find("task.world:9:3: warning: 'threshold' has no effect in a task objective"), std::string::npos)
      << text;
  EXPECT_NE(text.find("task.world:10:3: warning: 'commit reward' has no effect in a task objective"), std::string::npos)
      << text;
}

// A placement far from the rest of its room (a mistyped coordinate) is warned of.
TEST(DslLanguage, APlacementFarFromTheRestOfItsRoomIsWarnedOf) {
  const std::string rooms =
      "world flat\nsensor { reference volume 0.1 l }\nobject mug kind mug volume 0.3 l\n"
      "room kitchen { placement fridge at (1, 0.5)  placement sink at (3, 0.5)  placement oven at ";
  DiagnosticSink typo;
  loadWorldFromString(rooms + "(25, 0.5) }\n", "typo.world", typo);
  ASSERT_FALSE(typo.hasErrors()) << typo.renderToString();
  EXPECT_NE(typo.renderToString().find("placement 'oven' is 22 m from the nearest other placement of room "
                                       "'kitchen' ('sink')"),
            std::string::npos)
      << typo.renderToString();
  DiagnosticSink fine;
  loadWorldFromString(rooms + "(2.5, 0.5) }\n", "fine.world", fine);
  EXPECT_TRUE(fine.diagnostics().empty()) << fine.renderToString();
}

// A value refused has its own error, and no warning reasons from what stands
// in for it (audit O: the default reference volume, an infinite distance).
TEST(DslLanguage, NoWarningReasonsFromARefusedValue) {
  const std::string house = "world flat\nobject mug kind mug volume 0.3 l\n";
  DiagnosticSink volume;
  loadWorldFromString(
      house + "room k { placement a at (1, 1) placement b at (2, 1) }\nsensor { reference volume 0 l }\n",
      "volume.world", volume);
  ASSERT_TRUE(volume.hasErrors());
  EXPECT_EQ(volume.renderToString().find("the camera finds"), std::string::npos) << volume.renderToString();
  DiagnosticSink far;
  loadWorldFromString(house + "room k { placement a at (1, 1) placement b at (1e309, 1) placement c at (2, 1) }\n",
                      "far.world", far);
  ASSERT_TRUE(far.hasErrors());
  EXPECT_EQ(far.renderToString().find("from the nearest other placement"), std::string::npos) << far.renderToString();
}

// A run whose trace cannot fit in memory is warned of at its steps.
TEST(DslLanguage, ARunTooLongToKeepInMemoryIsWarnedOf) {
  const std::string house =
      "room a { placement p1 at (0,0) placement p2 at (1,0) }\nobject x volume 1 l\n"
      "scenario s { initially x at p1  steps ";
  DiagnosticSink huge;
  parseOk(house + "1000000000 }\n", &huge);
  EXPECT_NE(huge.renderToString().find("a run of 1000000000 steps keeps every step in memory"), std::string::npos)
      << huge.renderToString();
  DiagnosticSink usual;
  parseOk(house + "2000 }\n", &usual);
  EXPECT_TRUE(usual.diagnostics().empty()) << usual.renderToString();
}

// "at step N": from step N on, so the run's last step is a step a move may
// be at (its row shows the moved truth); the step after it is not.
TEST(DslLanguage, AMoveMayBeAtTheLastStep) {
  const std::string house =
      "room a { placement p1 at (0,0) placement p2 at (1,0) }\nobject x volume 1 l\n"
      "scenario s { initially x at p1  steps 10  at step ";
  WorldModel w = parseOk(house + "10 move x to p2 }\n");
  ASSERT_TRUE(w.scenario);
  EXPECT_EQ(w.scenario->placementAt(0, 10), 1);
  DiagnosticSink late;
  loadWorldFromString(house + "11 move x to p2 }\n", "late.world", late);
  EXPECT_NE(late.renderToString().find("step 11 is after the end of the run (10 steps)"), std::string::npos)
      << late.renderToString();
}

TEST(DslLineEnds, LoneCarriageReturnsEndLines) {
  // old Mac text: every line ends with a CR alone
  const std::string text =
      "room kitchen {\r  placement table at (1, 1)\r}\rplacement chair in kitchn at (2, 2)\rknowledge {\r  a.\r"
      "  nan::b.\r}\robject cup volume 1 l\r";
  DiagnosticSink sink;
  loadWorldFromString(text, "cr.world", sink);
  ASSERT_EQ(sink.errorCount(), 2u) << sink.renderToString();
  EXPECT_EQ(sink.diagnostics()[0].location.str(), "cr.world:4:20") << sink.renderToString();
  EXPECT_EQ(sink.diagnostics()[1].location.str(), "cr.world:7:3") << sink.renderToString();
  // the quoted source line is that line alone
  EXPECT_NE(sink.renderToString().find("\n  placement chair in kitchn at (2, 2)\n"), std::string::npos) << sink.renderToString();
}

TEST(DslLineEnds, TheProblogReaderEndsLinesAtLoneCarriageReturns) {
  semap::logic::Program program;
  DiagnosticSink sink;
  program.loadString("a.\r% a comment\rb(.\r", sink, "cr.pl");
  ASSERT_EQ(sink.errorCount(), 1u) << sink.renderToString();
  EXPECT_EQ(sink.diagnostics()[0].location.line, 3) << sink.renderToString();
}

}  // namespace

// A name forgotten at the end of a line is one error at the next line's
// keyword, whose hint says where the name goes; the statement after it is
// read whole (the bad corpus's name_forgotten_before_statement.world).
TEST(DslDiagnostics, ANameForgottenAtTheEndOfALineIsOneErrorThatSaysWhere) {
  DiagnosticSink sink;
  loadWorldFromString("room kitchen { placement a at (1, 1) }\nplacement p in\nobject mug kind mug volume 0.3 l\n",
                      "forgot.world", sink);
  ASSERT_EQ(sink.errorCount(), 1u) << sink.renderToString();
  EXPECT_EQ(sink.diagnostics()[0].location.line, 3);
  EXPECT_EQ(sink.diagnostics()[0].hint, "the name is missing at the end of line 2, after 'in'")
      << sink.renderToString();
}
