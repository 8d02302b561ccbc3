// The paper's claims, checked on the outputs of `semap run` (short versions
// of the apartment experiments with the quick configuration). They need the
// whole pipeline (DSL, compiler, inference, solver plugins): a test skips,
// saying why, when `semap run` is not available in this build.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kCli = SEMAP_CLI;
const std::string kExamples = std::string(SEMAP_SOURCE_DIR) + "/examples/apartment/";

int shell(const std::string& command) {
  const std::string full = "SEMAP_PLUGIN_PATH='" + std::string(SEMAP_PLUGIN_DIR) + "' " + command;
  const int rc = std::system(full.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

using Table = std::vector<std::map<std::string, std::string>>;

Table readCsv(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "missing " << path;
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream s(line);
    std::string h;
    while (std::getline(s, h, ',')) header.push_back(h);
  }
  Table rows;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> row;
    std::stringstream s(line);
    std::string f;
    for (size_t k = 0; k < header.size() && std::getline(s, f, ','); ++k) row[header[k]] = f;
    rows.push_back(row);
  }
  return rows;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string outDir(const std::string& name) {
  const fs::path dir = fs::path(SEMAP_BINARY_DIR) / "test-runs" / name;
  fs::remove_all(dir);
  return dir.string();
}

/// Runs `semap [globals] run ARGS` quietly with the quick configuration; returns the exit code.
int semapRun(const std::string& args, const std::string& globals = "") {
  return shell("'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples + "quick.toml' " + globals + " run " +
               args + " --no-plots --quiet >/dev/null 2>&1");
}

/// object -> per step Hellinger distance
std::map<std::string, std::vector<double>> hellingerByObject(const Table& steps) {
  std::map<std::string, std::vector<double>> out;
  for (const auto& r : steps) out[r.at("object")].push_back(std::stod(r.at("hellinger")));
  return out;
}

TEST(Experiments, StaticHellingerStartsAt080AndFallsAndTheDiningRoomIsLeastVisited) {
  const auto out = outDir("static");
  ASSERT_EQ(semapRun("'" + kExamples + "static.world' --out '" + out + "'", "--set run.steps=150"), 0);
  const auto steps = readCsv(out + "/steps.csv");
  ASSERT_FALSE(steps.empty());
  for (const char* c : {"step", "partition", "action", "observation", "object", "true_placement", "belief_true",
                        "hellinger"})
    EXPECT_TRUE(steps.front().count(c)) << "steps.csv lacks column " << c;
  const auto h = hellingerByObject(steps);
  ASSERT_EQ(h.size(), 3u);
  for (const auto& [object, series] : h) {
    EXPECT_NEAR(series.front(), 0.804, 0.005) << object << " starts uniform over 8 placements";
    double tail = 0;
    for (size_t k = series.size() - 20; k < series.size(); ++k) tail += series[k] / 20;
    EXPECT_LT(tail, series.front() - 0.2) << object << ": the distance falls";
  }
  const auto decisions = readCsv(out + "/decisions.csv");
  std::map<std::string, int> selected;
  for (const auto& r : decisions) selected[r.at("partition")] += std::stoi(r.at("selected"));
  ASSERT_TRUE(selected.count("dining_room"));
  for (const auto& [p, n] : selected) EXPECT_LE(selected["dining_room"], n) << "dining room vs " << p;
  ASSERT_TRUE(fs::exists(out + "/manifest.json"));
  // every file read is in `inputs`, the --config file after the world's (audit R: it was left out)
  const auto inputs = nlohmann::json::parse(readText(out + "/manifest.json")).at("inputs");
  ASSERT_GE(inputs.size(), 2u);
  EXPECT_NE(inputs.front().get<std::string>().find("static.world: "), std::string::npos) << inputs;
  EXPECT_NE(inputs.back().get<std::string>().find("quick.toml: "), std::string::npos) << inputs;
}

TEST(Experiments, DynamicPeaksAfterEachChangeThenRecovers) {
  const auto out = outDir("dynamic");
  ASSERT_EQ(semapRun("'" + kExamples + "dynamic.world' --out '" + out + "'"), 0);
  const auto steps = readCsv(out + "/steps.csv");
  std::map<std::string, std::vector<std::pair<std::string, double>>> series;  // object -> (truth, H) per step
  for (const auto& r : steps) series[r.at("object")].push_back({r.at("true_placement"), std::stod(r.at("hellinger"))});
  int changes = 0, recovered = 0, peaks = 0;
  for (const auto& [object, s] : series)
    for (size_t k = 1; k < s.size(); ++k) {
      if (s[k].first == s[k - 1].first) continue;
      ++changes;
      double peak = 0;
      size_t end = k;
      while (end < s.size() && (end == k || s[end].first == s[end - 1].first)) peak = std::max(peak, s[end++].second);
      // an object the robot knew (H under 0.5) is lost for a while: a peak
      // follows; one it had already lost has nothing left to lose
      if (s[k - 1].second < 0.5) {
        EXPECT_GT(peak, s[k - 1].second) << object << " moved at step " << k << ": a peak follows";
      }
      peaks += peak > s[k - 1].second;
      for (size_t m = k; m < end; ++m)
        if (s[m].second <= 0.5) {
          ++recovered;
          break;
        }
    }
  EXPECT_EQ(changes, 4) << "Table 2 moves mug_gray twice and pringles twice";
  EXPECT_GE(peaks, 3) << "(nearly) every change is followed by a peak";
  EXPECT_GE(recovered, 3) << "the belief recovers after (nearly) every change";
}

TEST(Experiments, RobustnessWithTwiceTheErrorsStaysClose) {
  const auto out = outDir("robustness");
  ASSERT_EQ(semapRun("'" + kExamples + "robustness.world' --scenario fig4f --sweep-error 1,2 --seeds 2 --out '" + out + "'",
                     "--set run.steps=120"),
            0);
  const auto runs = readCsv(out + "/sweep.csv");
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[1].at("run"), "1") << "the run's index under the root seed (its stream run/1), not a seed";
  const auto rows = readCsv(out + "/sweep_summary.csv");
  ASSERT_EQ(rows.size(), 2u);
  const double e1 = std::stod(rows[0].at("mean_hellinger"));
  const double e2 = std::stod(rows[1].at("mean_hellinger"));
  EXPECT_LT(e1, 0.6);
  EXPECT_LT(e2 - e1, 0.15) << "E = 1: " << e1 << ", E = 2: " << e2;
  const auto manifest = nlohmann::json::parse(readText(out + "/manifest.json"));
  EXPECT_EQ(manifest.at("error_factors"), nlohmann::json({1.0, 2.0}));
  EXPECT_FALSE(manifest.contains("error_factor")) << "no single E: the sweep ran two";
}

// The camera's consistency test tells a wrong sensor model from a right one:
// at E = 1 the answers are as likely as the model predicts (z near 0), at
// E = 3 far less (the summary says so, the manifest lists the alarm).
TEST(Experiments, TheCameraConsistencyTestFindsAWrongSensorModel) {
  std::map<std::string, nlohmann::json> manifests;
  for (const std::string e : {"1", "3"}) {
    const auto out = outDir("camera-" + e);
    ASSERT_EQ(semapRun("'" + kExamples + "static.world' --error-factor " + e + " --out '" + out + "'"), 0);
    manifests[e] = nlohmann::json::parse(readText(out + "/manifest.json"));
    EXPECT_NE(readText(out + "/summary.txt").find("camera consistency: z = "), std::string::npos);
  }
  EXPECT_GT(manifests["1"].at("camera_run_z").get<double>(), -2.0) << manifests["1"].dump().substr(0, 300);
  EXPECT_TRUE(manifests["1"].at("camera_alarms").empty());
  EXPECT_GT(manifests["1"].at("camera_looks").get<int>(), 50);
  EXPECT_LT(manifests["3"].at("camera_run_z").get<double>(), -4.0);
  EXPECT_FALSE(manifests["3"].at("camera_alarms").empty());
}

TEST(Experiments, TheProgramUpdateKeepsWhatAFailedPlaceReveals) {
  // fig4g: the robot holds the can and tries a place in the kitchen, where
  // the pringles are not. The local belief conditions on that outcome;
  // the program's update must too (it used the camera's answers only), so
  // both updates give the same beliefs at every step.
  std::map<std::string, Table> runs;
  for (const char* update : {"program", "lift"}) {
    const auto out = outDir(std::string("carry-update-") + update);
    ASSERT_EQ(semapRun("'" + kExamples + "carry.world' --scenario fig4g --update " + update + " --out '" + out + "'"), 0);
    runs[update] = readCsv(out + "/steps.csv");
  }
  const Table& program = runs["program"];
  const Table& lift = runs["lift"];
  ASSERT_EQ(program.size(), lift.size());
  bool failedPlace = false;
  for (size_t k = 0; k < program.size(); ++k) {
    ASSERT_EQ(program[k].at("action"), lift[k].at("action")) << "row " << k;
    EXPECT_NEAR(std::stod(program[k].at("belief_true")), std::stod(lift[k].at("belief_true")), 1e-6)
        << "step " << program[k].at("step") << " " << program[k].at("object");
    failedPlace |= program[k].at("action").rfind("place_", 0) == 0 && program[k].at("holding") == "1";
  }
  EXPECT_TRUE(failedPlace) << "the scenario no longer tries a place where the target is not";
}

TEST(Experiments, CarryTaskCompletesInBothConfigurations) {
  // With the main job's configuration and several seeds: before partitions
  // could hand the task off (carry_out), fig4h with seed 3 never grasped the
  // can. Its room held no pringles, so grasping it was worth nothing there.
  for (const char* scenario : {"fig4g", "fig4h"})
    for (int seed = 1; seed <= 4; ++seed) {
      const std::string what = std::string(scenario) + " seed " + std::to_string(seed);
      const auto out = outDir("carry-" + std::string(scenario) + "-" + std::to_string(seed));
      ASSERT_EQ(shell("'" + kCli + "' --seed " + std::to_string(seed) + " --threads 1 --config '" + kExamples +
                      "experiments.toml' run '" + kExamples + "carry.world' --scenario " + scenario + " --out '" +
                      out + "' --no-plots --quiet >/dev/null 2>&1"),
                0)
          << what;
      std::ifstream in(out + "/manifest.json");
      const auto m = nlohmann::json::parse(in);
      EXPECT_TRUE(m.at("task_completed").get<bool>()) << what;
    }
  // fig4h as the paper tells it: the pringles are seen first, then the can
  // is found in another room, grasped, and brought back to them.
  const Table steps = readCsv((fs::path(SEMAP_BINARY_DIR) / "test-runs" / "carry-fig4h-1" / "steps.csv").string());
  int seenPringles = -1, grasped = -1, placed = -1;
  std::string graspRoom, placeRoom;
  for (const auto& r : steps) {
    const int step = std::stoi(r.at("step"));
    if (seenPringles < 0 && r.at("observation").find("pringles=yes") != std::string::npos) seenPringles = step;
    if (grasped < 0 && r.at("action") == "grasp_cocacola") grasped = step, graspRoom = r.at("partition");
    if (r.at("action") == "place_cocacola") placed = step, placeRoom = r.at("partition");
  }
  ASSERT_GE(seenPringles, 0);
  ASSERT_GE(grasped, 0);
  EXPECT_LT(seenPringles, grasped);
  EXPECT_NE(graspRoom, placeRoom) << "grasped and delivered in the same room";
  EXPECT_GT(placed, grasped);
}

TEST(Experiments, ResumingAnInterruptedRunGivesTheSameTrace) {
  const auto whole = outDir("resume-whole");
  const auto part = outDir("resume-part");
  const std::string world = "'" + kExamples + "static.world'";
  const std::string steps = "--set run.steps=60";
  ASSERT_EQ(semapRun(world + " --out '" + part + "' --stop-after 25", steps), 0);
  ASSERT_TRUE(fs::exists(part + "/checkpoint.json"));
  const auto solved = nlohmann::json::parse(readText(part + "/manifest.json")).at("partitions");
  ASSERT_EQ(semapRun(world + " --resume '" + part + "/checkpoint.json'", steps), 0);
  // the resumed run reuses the policies, and its manifest reports their solve, not bounds of 0
  const auto reused = nlohmann::json::parse(readText(part + "/manifest.json")).at("partitions");
  ASSERT_EQ(reused.size(), solved.size());
  for (size_t n = 0; n < solved.size(); ++n) {
    EXPECT_TRUE(reused[n].at("cached").get<bool>());
    EXPECT_EQ(reused[n].at("lower_bound"), solved[n].at("lower_bound")) << reused[n].dump();
    EXPECT_EQ(reused[n].value("upper_bound", nlohmann::json()), solved[n].value("upper_bound", nlohmann::json()));
    EXPECT_EQ(reused[n].at("solved_status"), solved[n].at("status"));
  }
  // the same policies (an anytime solve under a time limit may differ run to run)
  ASSERT_EQ(semapRun(world + " --out '" + whole + "' --policies '" + part + "/policies.json'", steps), 0);
  std::ifstream a(whole + "/steps.csv"), b(part + "/steps.csv");
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_FALSE(sa.str().empty());
  EXPECT_EQ(sa.str(), sb.str());
}

// A sensitivity sweep solves only the values whose models it does not know:
// given a run's --policies, the world's own value reuses them and gives that
// run's mean; a value that changes the models is solved, and a value that
// changes none (the decay is the coordinator's) reuses the policies too.
TEST(Experiments, ASensitivitySweepSolvesOnlyTheModelsItDoesNotKnow) {
  const auto single = outDir("vary-policies-run");
  const std::string world = "'" + kExamples + "static.world'";
  const std::string steps = "--set run.steps=30";
  ASSERT_EQ(semapRun(world + " --out '" + single + "' --save-policies", steps), 0);
  auto sweep = [&](const std::string& name, const std::string& vary, const std::string& policies) {
    const auto out = outDir(name);
    EXPECT_EQ(semapRun(world + " --out '" + out + "' --vary " + vary + " --seeds 1" + policies, steps), 0);
    return nlohmann::json::parse(readText(out + "/manifest.json")).at("results");
  };
  auto cached = [](const nlohmann::json& result) {
    std::vector<bool> out;
    for (const auto& p : result.at("partitions")) out.push_back(p.at("cached").get<bool>());
    return out;
  };
  const std::vector<bool> all(4, true), none(4, false);
  const auto fp = sweep("vary-policies-fp", "false_positive=0.05,0.1", " --policies '" + single + "/policies.json'");
  ASSERT_EQ(fp.size(), 2u);
  EXPECT_EQ(cached(fp[0]), all) << fp[0].dump();
  EXPECT_EQ(cached(fp[1]), none) << fp[1].dump();
  // the reused value's seed 0 is the run itself
  std::ostringstream printed;
  printed << "mean Hellinger distance " << std::fixed << std::setprecision(3)
          << fp[0].at("per_seed").at(0).get<double>();
  EXPECT_NE(readText(single + "/summary.txt").find(printed.str()), std::string::npos)
      << printed.str() << "\n"
      << readText(single + "/summary.txt");
  // without --policies: the first value is solved, the second one reuses it
  const auto decay = sweep("vary-policies-decay", "decay=0.01,0.02", "");
  ASSERT_EQ(decay.size(), 2u);
  EXPECT_EQ(cached(decay[0]), none) << decay[0].dump();
  EXPECT_EQ(cached(decay[1]), all) << decay[1].dump();
  EXPECT_EQ(decay[1].at("partitions").at(0).at("lower_bound"), decay[0].at("partitions").at(0).at("lower_bound"));
}

}  // namespace

TEST(Experiments, APolicyNoBetterThanStoppingIsWarnedAbout) {
  auto runLog = [](const std::string& name, const std::string& globals) {
    const std::string out = outDir(name);
    const std::string log = out + ".log";
    EXPECT_EQ(shell("'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples + "quick.toml' " + globals +
                    " run '" + kExamples + "static.world' --out '" + out + "' --no-plots --quiet --stop-after 2 >'" +
                    log + "' 2>&1"),
              0);
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  // one SARSOP trial leaves every room at the stop value under a loose upper bound
  const std::string starved = runLog("warn-stop", "--set solver.max_iterations=1");
  EXPECT_NE(starved.find("partition living_room: the solved policy is worth no more than doing nothing"),
            std::string::npos)
      << starved;
  // a time limit that ends every solve before its first bound: no upper
  // bound to compare, but the solve was cut short (audit O: no warning)
  const std::string cut = runLog("warn-cut", "--set solver.timeout=1e-9");
  EXPECT_NE(cut.find("the solve stopped (time_limit)"), std::string::npos) << cut;
  EXPECT_NE(cut.find("worth no more than doing nothing"), std::string::npos) << cut;
  const std::string solved = runLog("warn-none", "");
  EXPECT_EQ(solved.find("worth no more than doing nothing"), std::string::npos) << solved;
}

TEST(Experiments, SolvesStopAtTheMemoryLimitAndTheRunGoesOn) {
  // 1 MB is passed before any solve starts: every partition keeps the policy
  // its solver has at once (SARSOP's blind policies), the manifest and the log
  // say why, and the run still completes
  const std::string out = outDir("memory-limit");
  const std::string log = out + ".log";
  ASSERT_EQ(
      shell("'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples + "quick.toml' --set solver.memory=1 run '" +
            kExamples + "static.world' --out '" + out + "' --no-plots --quiet --stop-after 2 >'" + log + "' 2>&1"),
      0);
  std::ifstream in(fs::path(out) / "manifest.json");
  const auto manifest = nlohmann::json::parse(in);
  ASSERT_FALSE(manifest["partitions"].empty());
  for (const auto& p : manifest["partitions"]) {
    EXPECT_EQ(p["status"], "memory_limit") << p.dump();
    EXPECT_GT(p["alpha_vectors"].get<int>(), 0) << p.dump();
  }
  std::ifstream logIn(log);
  std::stringstream text;
  text << logIn.rdbuf();
  EXPECT_NE(text.str().find("the solve stopped at the memory limit (solver.memory = 1"), std::string::npos)
      << text.str();
  EXPECT_EQ(readCsv(out + "/steps.csv").empty(), false);
}

TEST(Experiments, APathTheSystemRefusesIsBadInputNotAnInternalError) {
  // found by fuzzing: std::filesystem's exception for a 5 000-character name
  // ("File name too long") reached main as an internal error, exit 4
  const std::string longName = "/tmp/" + std::string(5000, 'x');
  const std::string log = outDir("long-path") + ".log";
  EXPECT_EQ(shell("'" + kCli + "' run '" + kExamples + "static.world' --resume '" + longName + "/checkpoint.json' >'" +
                  log + "' 2>&1"),
            2);  // a file named on the command line that the system refuses: a usage error
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("File name too long"), std::string::npos) << text.str();
  EXPECT_EQ(text.str().find("internal error"), std::string::npos) << text.str();
}

TEST(Experiments, AnOutputFolderThatCannotBeMadeIsAnErrorBeforeAnySolve) {
  const std::string blocker = outDir("blocker");
  std::ofstream(blocker) << "a file where the output folder should go\n";
  const std::string log = blocker + ".log";
  // --log-level info: every solved partition logs a line
  const int rc = shell("'" + kCli + "' --log-level info --config '" + kExamples + "quick.toml' run '" + kExamples +
                       "static.world' --out '" + blocker + "/run' --no-plots >'" + log + "' 2>&1");
  EXPECT_EQ(rc, 1);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(blocker + "/run: cannot create the output folder"), std::string::npos) << text.str();
  EXPECT_EQ(text.str().find("vectors"), std::string::npos) << "no partition was solved first:\n" << text.str();
}

TEST(Experiments, ResumingFromAFolderIsAnError) {
  const std::string folder = outDir("resume-folder");
  std::filesystem::create_directories(folder);
  const std::string log = folder + ".log";
  EXPECT_EQ(shell("'" + kCli + "' --config '" + kExamples + "quick.toml' run '" + kExamples +
                  "static.world' --resume '" + folder + "' >'" + log + "' 2>&1"),
            2);  // as every command-line file that is a folder (exit 1 until 2026-12-25)
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("--resume: File is actually a directory: " + folder), std::string::npos) << text.str();
}

TEST(Experiments, ARunIsNotWrittenOverAnotherUnasked) {
  const std::string out = outDir("twice");
  const std::string args = "'" + kExamples + "static.world' --out '" + out + "'";
  ASSERT_EQ(semapRun(args, "--set run.steps=4"), 0);
  ASSERT_TRUE(fs::exists(out + "/manifest.json"));
  const auto before = fs::last_write_time(out + "/steps.csv");
  const std::string log = out + ".log";
  EXPECT_EQ(shell("'" + kCli + "' --config '" + kExamples + "quick.toml' --set run.steps=4 run " + args +
                  " --no-plots --quiet >'" + log + "' 2>&1"),
            1);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("already holds a run"), std::string::npos) << text.str();
  EXPECT_EQ(fs::last_write_time(out + "/steps.csv"), before) << "the first run's trace was rewritten";
  EXPECT_EQ(semapRun(args + " --overwrite", "--set run.steps=4"), 0);
  // nor by a resume whose --out is another run's folder (its own folder is where it continues)
  const std::string part = outDir("twice-part");
  ASSERT_EQ(semapRun("'" + kExamples + "static.world' --out '" + part + "' --stop-after 2", "--set run.steps=30"), 0);
  ASSERT_TRUE(fs::exists(part + "/checkpoint.json"));
  const auto kept = fs::last_write_time(out + "/steps.csv");
  EXPECT_EQ(shell("'" + kCli + "' --config '" + kExamples + "quick.toml' --set run.steps=30 run '" + kExamples +
                  "static.world' --resume '" + part + "/checkpoint.json' --out '" + out + "' --no-plots --quiet >'" +
                  log + "' 2>&1"),
            1);
  EXPECT_EQ(fs::last_write_time(out + "/steps.csv"), kept) << "a resume wrote over another run";
  // a refused resume (other settings) writes nothing into its --out folder
  const std::string fresh = outDir("twice-refused");
  fs::remove_all(fresh);
  EXPECT_EQ(shell("'" + kCli + "' --config '" + kExamples + "quick.toml' --set run.steps=31 run '" + kExamples +
                  "static.world' --resume '" + part + "/checkpoint.json' --out '" + fresh + "' --no-plots --quiet >'" +
                  log + "' 2>&1"),
            1);
  EXPECT_FALSE(fs::exists(fresh + "/policies.json"));
  EXPECT_EQ(semapRun("'" + kExamples + "static.world' --resume '" + part + "/checkpoint.json'", "--set run.steps=30"),
            0);
}

namespace {

/// The first row of decisions.csv: V_n(b^n) of every partition before any step.
std::string firstDecisionValues(const std::string& out) {
  std::string values;
  for (const auto& r : readCsv(out + "/decisions.csv"))
    if (r.at("step") == "0") values += r.at("value") + " ";
  return values;
}

}  // namespace

// A run without --seed takes its scenario's `seed` and says so (it said
// "default" for any seed not given).
TEST(Experiments, TheSeedOfAScenarioIsAnnouncedAsTheScenarios) {
  const auto out = outDir("scenario-seed");
  const std::string log = out + ".log";
  ASSERT_EQ(shell("'" + kCli + "' --threads 1 --config '" + kExamples + "quick.toml' --set run.steps=2 run '" +
                  kExamples + "static.world' --out '" + out + "' --overwrite --no-plots >/dev/null 2>'" + log + "'"),
            0);
  EXPECT_NE(readText(log).find("seed: 1 (scenario static's; --seed S to change)"), std::string::npos) << readText(log);
  // --quiet says nothing: the manifest records the seed
  ASSERT_EQ(shell("'" + kCli + "' --threads 1 --config '" + kExamples + "quick.toml' --set run.steps=2 run '" +
                  kExamples + "static.world' --out '" + out + "' --overwrite --no-plots --quiet 2>'" + log + "'"),
            0);
  EXPECT_EQ(readText(log).find("seed:"), std::string::npos) << readText(log);
}

TEST(Experiments, TheSamplingBackendOfARunIsSeededByTheRunsSeed) {
  // SARSOP draws nothing, so before any step the partitions' values depend on
  // the models alone, whose detection tables the sampling backend estimates:
  // they must follow --seed (the backend ran on seed 0 whatever the seed).
  // The global options follow the command here, as the docs write them.
  auto run = [](const std::string& name, const std::string& inference, int seed) {
    const std::string out = outDir(name);
    EXPECT_EQ(shell("'" + kCli + "' run '" + kExamples + "static.world' --out '" + out + "' --no-plots --quiet " +
                    "--seed " + std::to_string(seed) + " --threads 1 --set inference.name=" + inference +
                    " --set solver.max_iterations=100 --set run.steps=1 >/dev/null 2>&1"),
              0);
    std::ifstream in(out + "/manifest.json");
    EXPECT_EQ(nlohmann::json::parse(in).at("seed").get<int>(), seed) << "--seed after the command is taken";
    return firstDecisionValues(out);
  };
  const std::string one = run("sampling-seed-1", "sampling", 1);
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(run("sampling-seed-1-again", "sampling", 1), one) << "a seed gives the same run";
  EXPECT_NE(run("sampling-seed-2", "sampling", 2), one) << "another seed, other sampled detection tables";
  EXPECT_EQ(run("exact-seed-1", "exact", 1), run("exact-seed-2", "exact", 2)) << "exact inference draws nothing";
}

// A run that fails mid-way (here: the test backend `flaky`, exact inference
// that throws at its third call with evidence, i.e. in the third episode's
// global update) exits 3 with the plugin's error. The failed macro step is
// undone: the run leaves its steps until the step before, a summary, a
// manifest marked failed with the message listing only what it wrote, and a
// checkpoint from which the run resumes (here with `exact`, which computes
// the same models) to the trace of a run that never failed.
TEST(Experiments, ARunThatFailsMidWayLeavesACheckpointThatResumesIt) {
  const auto out = outDir("failed-run");
  const std::string log = out + ".log";
  const std::string path =
      "SEMAP_PLUGIN_PATH='" + std::string(SEMAP_PLUGIN_DIR) + ":" + SEMAP_FIXTURE_DIR + "/plugins' ";
  const std::string base =
      path + "'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples + "quick.toml' --set run.steps=40 ";
  const std::string world = " run '" + kExamples + "static.world' --no-plots --quiet";
  EXPECT_EQ(shell(base + "--set inference.name=flaky --set inference.fail_at=3" + world + " --out '" + out + "' >'" +
                  log + "' 2>&1"),
            3);
  const std::string err = readText(log);
  EXPECT_NE(err.find("failing on purpose at call 3"), std::string::npos) << err;
  ASSERT_TRUE(fs::exists(out + "/manifest.json")) << err;
  std::ifstream in(out + "/manifest.json");
  const auto manifest = nlohmann::json::parse(in);
  EXPECT_TRUE(manifest.at("failed").get<bool>());
  EXPECT_NE(manifest.at("error").get<std::string>().find("plugin 'flaky'"), std::string::npos);
  const int failedAfter = manifest.at("steps").get<int>();
  EXPECT_GT(failedAfter, 1);
  EXPECT_LT(failedAfter, 40);
  const auto listed = manifest.at("outputs").get<std::vector<std::string>>();
  for (const auto& f : listed) EXPECT_TRUE(fs::exists(out + "/" + f)) << "listed, not written: " << f;
  EXPECT_NE(std::find(listed.begin(), listed.end(), "checkpoint.json"), listed.end());
  const auto steps = readCsv(out + "/steps.csv");
  ASSERT_FALSE(steps.empty()) << "the steps before the failure are kept";
  EXPECT_EQ(std::stoi(steps.back().at("step")), failedAfter) << "nothing of the failed macro step is kept";
  EXPECT_NE(readText(out + "/summary.txt").find("resume from step " + std::to_string(failedAfter)), std::string::npos);

  ASSERT_EQ(shell(base + world + " --resume '" + out + "/checkpoint.json' >>'" + log + "' 2>&1"), 0) << readText(log);
  const auto whole = outDir("failed-run-whole");
  ASSERT_EQ(shell(base + world + " --out '" + whole + "' --policies '" + out + "/policies.json' >/dev/null 2>&1"), 0);
  EXPECT_EQ(readText(whole + "/steps.csv"), readText(out + "/steps.csv"));
  // a run that completes says so
  std::ifstream okIn(whole + "/manifest.json");
  const auto okManifest = nlohmann::json::parse(okIn);
  EXPECT_FALSE(okManifest.at("failed").get<bool>());
  EXPECT_FALSE(okManifest.contains("error"));
}

// A run whose first macro step fails keeps its start row: its summary and
// manifest give the initial map's distance, not a perfect 0 over no rows.
TEST(Experiments, ARunThatFailsInItsFirstMacroStepKeepsItsStartRow) {
  const auto out = outDir("failed-first-step");
  const std::string path =
      "SEMAP_PLUGIN_PATH='" + std::string(SEMAP_PLUGIN_DIR) + ":" + SEMAP_FIXTURE_DIR + "/plugins' ";
  EXPECT_EQ(shell(path + "'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples +
                  "quick.toml' --set run.steps=40 --set inference.name=flaky --set inference.fail_at=1 run '" +
                  kExamples + "static.world' --no-plots --quiet --out '" + out + "' >/dev/null 2>&1"),
            3);
  const auto steps = readCsv(out + "/steps.csv");
  ASSERT_FALSE(steps.empty()) << "the start rows stay (one per object)";
  for (const auto& r : steps) EXPECT_EQ(r.at("step"), "0");
  std::ifstream in(out + "/manifest.json");
  const auto manifest = nlohmann::json::parse(in);
  EXPECT_TRUE(manifest.at("failed").get<bool>());
  EXPECT_EQ(manifest.at("steps").get<int>(), 0);
  EXPECT_GT(manifest.at("mean_hellinger").get<double>(), 0.1) << "the initial map is far from the truth";
}

// A sampling backend that cannot reach its effective sample size (min_ess set
// out of reach, no growth allowed) does not end the run: each such episode's
// global update falls back to the Eq. 13 lift of the local posterior, and the
// summary and manifest say at which steps.
TEST(Experiments, AnUpdateTheSamplerCannotMakePreciseEnoughIsLifted) {
  const auto out = outDir("lifted-updates");
  const std::string log = out + ".log";
  ASSERT_EQ(shell("'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples +
                  "quick.toml' --set inference.name=sampling --set inference.min_ess=1e9 --set inference.max_growth=1 "
                  "--set run.steps=30 run '" +
                  kExamples + "static.world' --out '" + out + "' --quiet --no-plots >'" + log + "' 2>&1"),
            0);
  const std::string err = readText(log);
  EXPECT_NE(err.find("fell back to lifting the local posterior"), std::string::npos) << err;
  EXPECT_NE(err.find("effective sample size"), std::string::npos) << err;
  std::ifstream in(out + "/manifest.json");
  const auto manifest = nlohmann::json::parse(in);
  EXPECT_FALSE(manifest.at("failed").get<bool>());
  const auto lifted = manifest.at("lifted_updates").get<std::vector<int>>();
  ASSERT_FALSE(lifted.empty());
  for (int step : lifted) {
    EXPECT_GT(step, 0);
    EXPECT_LE(step, 30);
  }
  EXPECT_NE(readText(out + "/summary.txt").find("instead of inference"), std::string::npos);
  EXPECT_EQ(manifest.at("steps").get<int>(), 30);
}

// A run stopped by a signal (Ctrl-C, a scheduler's SIGTERM) writes what it
// did, with a checkpoint and its policies to resume from, and exits 128 +
// the signal (until 2026-12-25 it died with nothing written, audit O).
TEST(Experiments, ASignalEndsARunWithItsRecordWritten) {
  const auto out = outDir("signalled");
  const std::string world = out + ".world";
  std::ofstream(world) << "import \"" << kExamples
                       << "static.world\"\n"
                          "scenario long { initially mug_gray at dining_table, cocacola at kitchen_table, "
                          "pringles at coffee_table  steps 100000000 }\n";
  const std::string log = out + ".log", rc = out + ".rc";
  // checkpoints every 5 steps say when the loop runs: the signal comes then
  const std::string script =
      "'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples + "quick.toml' --set run.checkpoint_every=5 run '" +
      world + "' --scenario long --out '" + out + "' --no-plots --quiet >'" + log + "' 2>&1 & pid=$!; " +
      "for i in $(seq 1200); do [ -f '" + out +
      "/checkpoint.json' ] && break; sleep 0.1; done; kill -INT $pid; wait $pid; echo $? >'" + rc + "'";
  std::ofstream(out + ".sh") << script << "\n";
  ASSERT_EQ(shell("bash '" + out + ".sh'"), 0);
  EXPECT_EQ(readText(rc), "130\n") << readText(log);
  EXPECT_NE(readText(log).find("stopped by a signal after step"), std::string::npos) << readText(log);
  std::ifstream in(out + "/manifest.json");
  ASSERT_TRUE(in.good()) << readText(log);
  const auto manifest = nlohmann::json::parse(in);
  EXPECT_TRUE(manifest.at("interrupted").get<bool>());
  EXPECT_FALSE(manifest.at("failed").get<bool>());
  EXPECT_GT(manifest.at("steps").get<int>(), 0);
  EXPECT_LT(manifest.at("steps").get<int>(), 100000000);
  EXPECT_TRUE(fs::exists(out + "/policies.json"));
  EXPECT_FALSE(readCsv(out + "/steps.csv").empty());
  EXPECT_NE(readText(out + "/summary.txt").find("interrupted: resume with --resume"), std::string::npos);
}

// Under a sensor without false positives, an object moved within an episode
// is seen at one placement and then at another: no world of the program
// explains both answers (P(e) = 0). That episode's update is lifted from the
// local posterior instead of ending the run (audit O: exit 1 after step 0).
TEST(Experiments, CameraAnswersNoWorldExplainsAreLifted) {
  const auto out = outDir("impossible-camera");
  const std::string world = out + ".world";
  std::ofstream(world) << "room a { placement p1 at (0, 0) placement p2 at (1, 0) }\n"
                          "room b { placement p3 at (3, 0) }\n"
                          "door a -- b at (2, 0)\n"
                          "object mug volume 0.3 l\n"
                          "object can volume 0.3 l\n"
                          "robot { start at p1 }\n"
                          "sensor { reference volume 0.1 l false positive 0 range 0.5 m }\n"
                          "scenario s { initially mug at p1, can at p3 at step 2 move mug to p2 steps 20 }\n";
  const std::string log = out + ".log";
  ASSERT_EQ(shell("'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples + "quick.toml' run '" + world +
                  "' --out '" + out + "' --quiet --no-plots >'" + log + "' 2>&1"),
            0)
      << readText(log);
  const std::string err = readText(log);
  EXPECT_NE(err.find("fell back to lifting the local posterior"), std::string::npos) << err;
  EXPECT_NE(err.find("probability 0"), std::string::npos) << err;
  std::ifstream in(out + "/manifest.json");
  const auto manifest = nlohmann::json::parse(in);
  EXPECT_FALSE(manifest.at("failed").get<bool>());
  EXPECT_EQ(manifest.at("steps").get<int>(), 20);
  EXPECT_FALSE(manifest.at("lifted_updates").get<std::vector<int>>().empty());
  // the lifted updates keep what the camera said: the mug is found where it was moved
  double atP2 = -1;
  for (const auto& r : readCsv(out + "/beliefs.csv"))
    if (r.at("step") == "20" && r.at("object") == "mug" && r.at("placement") == "p2")
      atP2 = std::stod(r.at("probability"));
  EXPECT_GT(atP2, 0.5);
}

// `semap online` reads its answers from a file (or named pipe) and writes its
// requests to another: a hello line first, one request per step, the global
// belief after every macro step, a done line last. Answers that say yes to
// every grasp and place and no to every look finish the carry task; an
// input that ends early ends the run without an error; a malformed answer
// is an input error naming the file and line.
TEST(Experiments, OnlineDrivesARobotThroughJsonLines) {
  const auto dir = outDir("online");
  fs::create_directories(dir);
  auto answers = [&](const std::string& name, int n, const std::string& bad = "",
                     const std::string& objects = R"("mug_gray": false, "cocacola": false, "pringles": false)") {
    std::ofstream f(dir + "/" + name);
    for (int k = 0; k < n; ++k)
      f << (k == 2 && !bad.empty() ? bad : R"({"ok": true, "seen": {)" + objects + "}}") << "\n";
    return dir + "/" + name;
  };
  auto online = [&](const std::string& world, const std::string& input, const std::string& output,
                    const std::string& log, const std::string& extra = "") {
    return shell("'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples + "quick.toml' online '" + kExamples +
                 world + "' --steps 25 --input '" + input + "' --output '" + output + "' " + extra + " 2>'" + log +
                 "'");
  };
  auto lines = [](const std::string& path) {
    std::vector<nlohmann::json> out;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
    return out;
  };
  ASSERT_EQ(online("static.world", answers("static.in", 40), dir + "/static.out", dir + "/static.log"), 0)
      << readText(dir + "/static.log");
  auto out = lines(dir + "/static.out");
  ASSERT_GE(out.size(), 3u);
  EXPECT_EQ(out.front().at("type"), "hello");
  EXPECT_EQ(out.front().at("start"), "coffee_table");
  EXPECT_EQ(out.back().at("type"), "done");
  EXPECT_EQ(out.back().at("steps"), 25);
  int beliefs = 0, requests = 0;
  for (const auto& m : out) {
    if (m.at("type") == "belief") {
      ++beliefs;
      for (const auto& [object, at] : m.at("objects").items()) {
        double sum = 0;
        for (const auto& [placement, p] : at.items()) sum += p.get<double>();
        EXPECT_NEAR(sum, 1, 1e-9) << object;
      }
    } else if (m.at("type") == "move" || m.at("type") == "look") {
      ++requests;
    }
  }
  EXPECT_GE(beliefs, 2);
  EXPECT_GE(requests, 10);

  ASSERT_EQ(online("carry.world", answers("carry.in", 40, "", R"("cocacola": false, "pringles": false)"),
                   dir + "/carry.out", dir + "/carry.log"),
            0)
      << readText(dir + "/carry.log");
  out = lines(dir + "/carry.out");
  EXPECT_TRUE(out.back().at("task_completed").get<bool>()) << out.back().dump();
  bool grasped = false, placed = false;
  for (const auto& m : out) {
    grasped |= m.at("type") == "grasp" && m.at("object") == "cocacola";
    placed |= m.at("type") == "place" && m.at("beside") == "pringles";
  }
  EXPECT_TRUE(grasped && placed);

  // the policies of the first run, saved and reused: the same requests
  ASSERT_EQ(online("static.world", answers("again.in", 40), dir + "/again.out", dir + "/again.log",
                   "--save-policies '" + dir + "/static.policies.json'"),
            0);
  ASSERT_EQ(online("static.world", answers("reuse.in", 40), dir + "/reuse.out", dir + "/reuse.log",
                   "--log-level info --policies '" + dir + "/static.policies.json'"),
            0);
  EXPECT_EQ(readText(dir + "/reuse.out"), readText(dir + "/again.out"));
  EXPECT_NE(readText(dir + "/reuse.log").find("cached"), std::string::npos) << readText(dir + "/reuse.log");
  ASSERT_EQ(online("static.world", answers("short.in", 3), dir + "/short.out", dir + "/short.log"), 0);
  EXPECT_NE(readText(dir + "/short.log").find("closed its stream"), std::string::npos) << readText(dir + "/short.log");
  // a reader of the requests that goes away ends the run too, not semap (no SIGPIPE)
  ASSERT_EQ(shell("/bin/sh -c \"( '" + kCli + "' --config '" + kExamples + "quick.toml' online '" + kExamples +
                  "static.world' --steps 25 --input '" + answers("pipe.in", 40) + "' 2>'" + dir +
                  "/pipe.log'; echo \\$? >'" + dir + "/pipe.rc' ) | head -c 1 >/dev/null\""),
            0);
  EXPECT_EQ(readText(dir + "/pipe.rc"), "0\n") << readText(dir + "/pipe.log");
  EXPECT_NE(readText(dir + "/pipe.log").find("stopped reading the requests"), std::string::npos)
      << readText(dir + "/pipe.log");
  // the input that ended early: a done line all the same, that says so
  out = lines(dir + "/short.out");
  EXPECT_EQ(out.back().at("type"), "done");
  EXPECT_EQ(out.back().at("reason"), "input_closed") << out.back().dump();
  EXPECT_TRUE(out.back().at("closed").get<bool>());
  // its steps are the last complete step: the request left unanswered is not one
  // (a look carries the step of the action it follows, which is counted;
  // a move, grasp or place the step before it)
  nlohmann::json lastRequest;
  for (const auto& m : out)
    if (m.contains("id")) lastRequest = m;
  ASSERT_FALSE(lastRequest.is_null());
  EXPECT_EQ(out.back().at("last_answered"), 3) << "three answers were given";
  EXPECT_EQ(lastRequest.at("id"), 4);
  EXPECT_EQ(out.back().at("steps").get<int>(),
            lastRequest.at("step").get<int>() - (lastRequest.at("type") == "look" ? 1 : 0))
      << lastRequest.dump() << " " << out.back().dump();
  EXPECT_EQ(lines(dir + "/static.out").back().at("reason"), "steps");
  EXPECT_EQ(lines(dir + "/carry.out").back().at("reason"), "task_completed");

  const std::string bad = answers("bad.in", 10, "{\"seen\": 3}");
  EXPECT_EQ(online("static.world", bad, dir + "/bad.out", dir + "/bad.log"), 1);
  EXPECT_NE(readText(dir + "/bad.log").find(bad + ":3: "), std::string::npos) << readText(dir + "/bad.log");
  // an error ends the run with a done line that carries it
  out = lines(dir + "/bad.out");
  EXPECT_EQ(out.back().at("reason"), "error") << out.back().dump();
  EXPECT_NE(out.back().at("error").get<std::string>().find(bad + ":3: "), std::string::npos) << out.back().dump();
  EXPECT_EQ(out.back().at("last_answered"), 2) << out.back().dump();
  // an answer whose envelope is right but whose "seen" is refused is not taken either (audit R: it counted)
  const std::string empty = answers("empty.in", 10, R"({"ok": true, "seen": {}})");
  EXPECT_EQ(online("static.world", empty, dir + "/empty.out", dir + "/empty.log"), 1);
  out = lines(dir + "/empty.out");
  EXPECT_NE(out.back().at("error").get<std::string>().find("\"seen\" needs true or false for 'mug_gray'"),
            std::string::npos)
      << out.back().dump();
  EXPECT_EQ(out.back().at("last_answered"), 2) << out.back().dump();
}

// `semap online --out` keeps a record: every line written and read, timed,
// in transcript.jsonl as it happens; the trace and a manifest at the end. A
// robot that stays silent meets --answer-timeout; SIGINT (what roslaunch
// sends) stops the run gracefully: the wait ends, the done line and the
// record are written, and semap exits 130.
TEST(Experiments, OnlineKeepsARecordAndStopsOnATimeoutOrASignal) {
  const auto dir = outDir("online-record");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cli = "'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples + "quick.toml' online '" +
                          kExamples + "static.world' --save-policies '" + dir + "/policies.json' ";
  {
    std::ofstream f(dir + "/answers.in");
    for (int k = 0; k < 40; ++k)
      f << R"({"ok": true, "seen": {"mug_gray": false, "cocacola": false, "pringles": false}})"
        << "\n";
  }
  ASSERT_EQ(shell(cli + "--steps 6 --input '" + dir + "/answers.in' --output '" + dir + "/requests.out' --out '" + dir +
                  "/rec' 2>'" + dir + "/rec.log'"),
            0)
      << readText(dir + "/rec.log");
  std::vector<nlohmann::json> transcript;
  {
    std::ifstream in(dir + "/rec/transcript.jsonl");
    for (std::string line; std::getline(in, line);) transcript.push_back(nlohmann::json::parse(line));
  }
  std::vector<std::string> requests;
  {
    std::ifstream in(dir + "/requests.out");
    for (std::string line; std::getline(in, line);) requests.push_back(line);
  }
  size_t written = 0, read = 0;
  double last = 0;
  for (const auto& entry : transcript) {
    EXPECT_GE(entry.at("t").get<double>(), last) << entry.dump();
    last = entry.at("t").get<double>();
    if (entry.contains("semap")) {
      ASSERT_LT(written, requests.size());
      EXPECT_EQ(entry.at("semap"), nlohmann::json::parse(requests[written++]));
    } else {
      EXPECT_EQ(entry.at("line").get<size_t>(), ++read) << entry.dump();
      EXPECT_NE(entry.at("robot").get<std::string>().find("\"seen\""), std::string::npos);
    }
  }
  EXPECT_EQ(written, requests.size()) << "every request is in the transcript, the done line included";
  EXPECT_GE(read, 3u);
  std::ifstream m(dir + "/rec/manifest.json");
  const auto manifest = nlohmann::json::parse(m);
  EXPECT_EQ(manifest.at("kind"), "online");
  EXPECT_EQ(manifest.at("reason"), "steps");
  EXPECT_EQ(manifest.at("steps"), 6);
  EXPECT_EQ(manifest.at("answer_timeout"), 600);
  for (const auto& f : manifest.at("outputs")) EXPECT_TRUE(fs::exists(dir + "/rec/" + f.get<std::string>())) << f;
  EXPECT_NE(readText(dir + "/rec/steps.csv").find("step,partition,action"), std::string::npos);
  // a folder that holds a run is not written over unasked
  EXPECT_EQ(shell(cli + "--steps 6 --input '" + dir + "/answers.in' --output /dev/null --out '" + dir + "/rec' 2>'" +
                  dir + "/again.log'"),
            1);
  EXPECT_NE(readText(dir + "/again.log").find("already holds a run"), std::string::npos)
      << readText(dir + "/again.log");
  // nor is one whose run was killed before its manifest: the transcript is its record
  fs::create_directories(dir + "/killed");
  { std::ofstream(dir + "/killed/transcript.jsonl") << "{}\n"; }
  EXPECT_EQ(shell(cli + "--steps 6 --input '" + dir + "/answers.in' --output /dev/null --out '" + dir + "/killed' 2>'" +
                  dir + "/killed.log'"),
            1);
  EXPECT_NE(readText(dir + "/killed.log").find("already holds a run (transcript.jsonl)"), std::string::npos)
      << readText(dir + "/killed.log");
  EXPECT_EQ(shell(cli + "--answer-timeout soon --input '" + dir + "/answers.in' --output /dev/null 2>/dev/null"), 2)
      << "a bad flag value is a usage error";

  // a silent robot: its named pipe stays open (a writer holds it) and says nothing
  const std::string reuse = "'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples + "quick.toml' online '" +
                            kExamples + "static.world' --policies '" + dir + "/policies.json' --input '" + dir +
                            "/silent.fifo' ";
  {
    std::ofstream f(dir + "/silent.sh");
    f << "mkfifo '" << dir << "/silent.fifo'\nexec 3<>'" << dir << "/silent.fifo'\n"
      << reuse << "--answer-timeout 0.5 --output '" << dir << "/silent.out' --out '" << dir << "/silent' 2>'" << dir
      << "/silent.log'\necho $? >'" << dir
      << "/silent.rc'\n"
      // SIGINT while semap waits for an answer
      << reuse << "--output '" << dir << "/int.out' --out '" << dir << "/int' 2>'" << dir << "/int.log' &\n"
      << "pid=$!\n"
      << "for i in $(seq 1 300); do grep -q '\"id\"' '" << dir << "/int.out' 2>/dev/null && break; sleep 0.1; done\n"
      << "kill -INT $pid\nwait $pid\necho $? >'" << dir
      << "/int.rc'\n"
      // a robot that opens the answers' pipe late: semap says what it waits for
      << "mkfifo '" << dir << "/late.fifo'\n(sleep 1.5; : >'" << dir << "/late.fifo') &\n"
      << "'" << kCli << "' --seed 1 --threads 1 --config '" << kExamples << "quick.toml' online '" << kExamples
      << "static.world' --policies '" << dir << "/policies.json' --input '" << dir
      << "/late.fifo' --output /dev/null 2>'" << dir << "/late.log'\n";
  }
  shell("sh '" + dir + "/silent.sh'");
  EXPECT_EQ(readText(dir + "/silent.rc"), "1\n") << readText(dir + "/silent.log");
  EXPECT_NE(readText(dir + "/silent.log").find("silent.fifo: no answer to the "), std::string::npos)
      << readText(dir + "/silent.log");
  EXPECT_NE(readText(dir + "/silent.log").find(" within 0.5 s (--answer-timeout)"), std::string::npos)
      << readText(dir + "/silent.log");
  std::ifstream sm(dir + "/silent/manifest.json");
  EXPECT_EQ(nlohmann::json::parse(sm).at("reason"), "error");

  EXPECT_NE(readText(dir + "/late.log").find("waiting for the robot to open " + dir + "/late.fifo for writing"),
            std::string::npos)
      << readText(dir + "/late.log");
  EXPECT_NE(readText(dir + "/late.log").find("semap online: ready after "), std::string::npos)
      << "the hello line is announced: " << readText(dir + "/late.log");

  EXPECT_EQ(readText(dir + "/int.rc"), "130\n") << readText(dir + "/int.log");
  std::vector<nlohmann::json> interrupted;
  {
    std::ifstream in(dir + "/int.out");
    for (std::string line; std::getline(in, line);) interrupted.push_back(nlohmann::json::parse(line));
  }
  ASSERT_FALSE(interrupted.empty());
  EXPECT_EQ(interrupted.back().at("type"), "done");
  EXPECT_EQ(interrupted.back().at("reason"), "interrupted");
  std::ifstream im(dir + "/int/manifest.json");
  EXPECT_EQ(nlohmann::json::parse(im).at("reason"), "interrupted");
}

// A disk that fills up (here a file-size limit) is an error naming the file,
// and the file it would have replaced stays whole (audit J: a truncated
// policies.json was renamed over the good one, with no error).
TEST(Experiments, AFullDiskIsAnErrorAndLeavesTheFileItWouldReplace) {
  const auto out = outDir("full-disk");
  const std::string run = "'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples +
                          "quick.toml' --set run.steps=3 run '" + kExamples + "static.world' --quiet --no-plots " +
                          "--save-policies --out '" + out + "' ";
  ASSERT_EQ(shell(run + ">/dev/null 2>&1"), 0);
  const std::string before = readText(out + "/policies.json");
  ASSERT_GT(before.size(), 300000u) << "larger than the limit below";
  const std::string log = out + ".log";
  EXPECT_EQ(shell("ulimit -f 256 && " + run + "--overwrite --policies '" + out + "/policies.json' >/dev/null 2>'" +
                  log + "'"),
            1)
      << readText(log);
  EXPECT_NE(readText(log).find(out + "/policies.json: write error"), std::string::npos) << readText(log);
  EXPECT_EQ(readText(out + "/policies.json"), before);
  for (const auto& entry : fs::directory_iterator(out))
    EXPECT_NE(entry.path().extension(), ".tmp") << "a temporary left behind: " << entry.path();
}

TEST(Experiments, TheManifestListsTheOutputsWrittenAndNoOthers) {
  for (const bool plots : {false, true}) {
    const auto out = outDir(plots ? "outputs-plots" : "outputs-no-plots");
    ASSERT_EQ(shell("'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples +
                    "quick.toml' --set run.steps=3 run '" + kExamples + "static.world' --out '" + out + "' --quiet" +
                    (plots ? "" : " --no-plots") + " >/dev/null 2>&1"),
              0);
    std::ifstream in(out + "/manifest.json");
    const auto listed = nlohmann::json::parse(in).at("outputs").get<std::vector<std::string>>();
    for (const auto& f : listed) EXPECT_TRUE(fs::exists(out + "/" + f)) << "listed, not written: " << f;
    // beliefs.csv: per step and object the whole belief, summing to 1, whose
    // true placement's row is steps.csv's belief_true
    std::map<std::pair<std::string, std::string>, double> sums, atTruth;
    std::map<std::tuple<std::string, std::string, std::string>, double> belief;
    for (const auto& r : readCsv(out + "/beliefs.csv")) {
      sums[{r.at("step"), r.at("object")}] += std::stod(r.at("probability"));
      belief[{r.at("step"), r.at("object"), r.at("placement")}] = std::stod(r.at("probability"));
    }
    const auto steps = readCsv(out + "/steps.csv");
    ASSERT_EQ(sums.size(), steps.size());
    for (const auto& [key, sum] : sums) EXPECT_NEAR(sum, 1, 1e-9) << key.first << " " << key.second;
    for (const auto& r : steps)
      EXPECT_NEAR(belief.at({r.at("step"), r.at("object"), r.at("true_placement")}), std::stod(r.at("belief_true")),
                  1e-9);
    const bool png = std::find(listed.begin(), listed.end(), "hellinger.png") != listed.end();
    EXPECT_EQ(png, fs::exists(out + "/hellinger.png")) << "plots " << plots;
    if (!plots) {
      EXPECT_FALSE(png) << "--no-plots draws nothing";
    }
    if (png) {
      // the script names the folder's own files: a moved folder re-plots where it is
      const std::string moved = out + "-moved";
      fs::remove_all(moved);
      fs::rename(out, moved);
      EXPECT_EQ(readText(moved + "/plots.gp").find(out), std::string::npos);
      fs::remove(moved + "/hellinger.png");
      EXPECT_EQ(shell("cd '" + moved + "' && gnuplot plots.gp >/dev/null 2>&1"), 0);
      EXPECT_TRUE(fs::exists(moved + "/hellinger.png"));
      const std::string title = readText(moved + "/plots.gp");
      EXPECT_NE(title.find("scenario static, E = 1 (cf. Fig. 4a): Hellinger"), std::string::npos) << title;
      // axis labels are text, not gnuplot's enhanced markup (move_cost is no subscript), and x spans the data
      EXPECT_NE(title.find("set xlabel 'step' noenhanced"), std::string::npos) << title;
      EXPECT_NE(title.find("set autoscale xfix"), std::string::npos) << title;
    }
  }
}

TEST(Experiments, AResumeOfAnotherScenarioOrErrorFactorIsRefused) {
  // static and dynamic share the house, so their models and policies are the
  // same: the checkpoint must say which scenario (and E) it belongs to
  const auto part = outDir("resume-other");
  ASSERT_EQ(semapRun("'" + kExamples + "static.world' --out '" + part + "' --stop-after 2", "--set run.steps=30"), 0);
  const std::string checkpoint = part + "/checkpoint.json";
  const std::string base =
      "'" + kCli + "' --seed 1 --threads 1 --config '" + kExamples + "quick.toml' --set run.steps=30 ";
  const std::string log = part + ".log";
  EXPECT_EQ(shell(base + "run '" + kExamples + "dynamic.world' --resume '" + checkpoint + "' --no-plots --quiet >'" +
                  log + "' 2>&1"),
            1);
  EXPECT_NE(readText(log).find("this run of world 'apartment', scenario 'dynamic'"), std::string::npos)
      << readText(log);
  EXPECT_EQ(shell(base + "run '" + kExamples + "static.world' --resume '" + checkpoint +
                  "' --error-factor 2 --no-plots --quiet >'" + log + "' 2>&1"),
            1);
  EXPECT_NE(readText(log).find("E = 1, this run has E = 2"), std::string::npos) << readText(log);
  // E = 0 (a perfect camera) is a factor like any other, as in a world file: taken, not read as "not given"
  EXPECT_EQ(shell(base + "run '" + kExamples + "static.world' --resume '" + checkpoint +
                  "' --error-factor 0 --no-plots --quiet >'" + log + "' 2>&1"),
            1);
  EXPECT_NE(readText(log).find("E = 1, this run has E = 0"), std::string::npos) << readText(log);
  // past a world file's own limit for E (1e12) it is a usage error, as there an error
  EXPECT_EQ(
      shell(base + "run '" + kExamples + "static.world' --error-factor 1e300 --no-plots --quiet >'" + log + "' 2>&1"),
      2);
  EXPECT_NE(readText(log).find("--error-factor: '1e300' is more than 1e+12"), std::string::npos) << readText(log);
  // so is each factor of a sweep, and a checkpoint that is not there (audit R: both were 1)
  for (const auto& [flags, says] : std::vector<std::pair<std::string, std::string>>{
           {"--sweep-error 1,1e13", "--sweep-error: '1e13' is more than 1e+12"},
           {"--sweep-error 1,-1", "'-1' is not a finite number >= 0"},
           {"--sweep-error abc", "'abc' is not a finite number >= 0"},
           {"--resume '" + part + "/none.json'", "--resume: File does not exist"},
           {"--resume '" + part + "'", "--resume: File is actually a directory"}}) {
    EXPECT_EQ(shell(base + "run '" + kExamples + "static.world' " + flags + " --no-plots --quiet >'" + log + "' 2>&1"),
              2)
        << flags;
    EXPECT_NE(readText(log).find(says), std::string::npos) << flags << ": " << readText(log);
  }
  // another seed changes the policies' identities: the refusal names the seed, not the model
  EXPECT_EQ(
      shell("'" + kCli + "' --seed 2 --threads 1 --config '" + kExamples + "quick.toml' --set run.steps=30 run '" +
            kExamples + "static.world' --resume '" + checkpoint + "' --no-plots --quiet >'" + log + "' 2>&1"),
      1);
  EXPECT_NE(readText(log).find("a run with seed 1, this run has seed 2"), std::string::npos) << readText(log);
  EXPECT_EQ(shell(base + "run '" + kExamples + "static.world' --resume '" + checkpoint + "' --no-plots --quiet >'" +
                  log + "' 2>&1"),
            0)
      << readText(log);
}

// What a manifest records reproduces the run: --budget is the configuration's
// run.max_partition_steps; a sensitivity sweep's manifest has a run's fields
// (scenario, E, update, inputs, plugins, outputs), and --vary budget solves
// the house once. --seeds without a sweep is refused, not ignored.
TEST(Experiments, AManifestRecordsWhatReproducesTheRun) {
  const auto out = outDir("manifest-budget");
  ASSERT_EQ(semapRun("'" + kExamples + "static.world' --out '" + out + "' --budget 6", "--set run.steps=3"), 0);
  const auto manifest = nlohmann::json::parse(readText(out + "/manifest.json"));
  EXPECT_NE(manifest.at("config").get<std::string>().find("max_partition_steps = 6"), std::string::npos)
      << manifest.at("config");
  // a partitioner's parameters keep their types (a count was written as "3")
  const auto clustered = outDir("manifest-cluster");
  ASSERT_EQ(semapRun("'" + kExamples + "static.world' --out '" + clustered + "'",
                     "--set run.steps=2 --set partitioner.name=cluster --set partitioner.max_placements=3 "
                     "--set partitioner.linkage=average"),
            0);
  const auto c = nlohmann::json::parse(readText(clustered + "/manifest.json"));
  EXPECT_EQ(c.at("partitioner_parameters").at("max_placements"), 3) << c.at("partitioner_parameters");
  EXPECT_EQ(c.at("partitioner_parameters").at("linkage"), "average");

  const auto vary = outDir("manifest-vary");
  ASSERT_EQ(semapRun("'" + kExamples + "static.world' --out '" + vary + "' --vary budget=6,12 --seeds 1",
                     "--set run.steps=5"),
            0);
  const auto m = nlohmann::json::parse(readText(vary + "/manifest.json"));
  for (const char* key :
       {"scenario", "error_factor", "global_update", "inputs", "plugins", "config", "outputs", "values"})
    EXPECT_TRUE(m.contains(key)) << key << " missing from " << m.dump().substr(0, 400);
  EXPECT_EQ(m.at("scenario"), "static");
  EXPECT_EQ(m.at("kind"), "sensitivity");
  for (const auto& f : m.at("outputs")) EXPECT_TRUE(fs::exists(vary + "/" + f.get<std::string>())) << f;
  const auto& results = m.at("results");
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].at("partitions"), results[1].at("partitions")) << "the budget needs no second solve";

  const std::string log = vary + ".log";
  EXPECT_EQ(shell("'" + kCli + "' --config '" + kExamples + "quick.toml' run '" + kExamples +
                  "static.world' --seeds 3 --no-plots --quiet >'" + log + "' 2>&1"),
            2);
  EXPECT_NE(readText(log).find("--seeds"), std::string::npos) << readText(log);
  EXPECT_NE(readText(log).find("one run has one seed"), std::string::npos) << readText(log);
}
