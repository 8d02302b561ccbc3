// The run configuration: TOML sections, --set overrides, and every error
// with file:line:col and "did you mean".
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "fixture_folder.hpp"
#include "semap/core/error.hpp"
#include "semap/plugin/config.hpp"

using namespace semap;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {
/// The rendered diagnostics of a config that must be refused.
std::string refusal(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parseRunConfig(text, "run.toml", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}
}  // namespace

TEST(RunConfig, DefaultsWithoutAFile) {
  RunConfig c = RunConfig::fromOverrides({});
  EXPECT_EQ(c.solver.name, "sarsop");
  EXPECT_EQ(c.inference.name, "exact");
  EXPECT_EQ(c.partitioner.name, "rooms");
  EXPECT_EQ(c.run.getInt("runs"), 4);  // seeds per point of a sweep
  pomdp::Termination t = c.termination();
  EXPECT_EQ(t.timeLimitSeconds, 10.0);
  EXPECT_EQ(t.maxIterations, std::numeric_limits<int64_t>::max());
}

// The printed configuration reads back to the same choice of partitions: it
// names a partitioner only when the configuration did (unnamed, the world's
// own partitions apply; writing the default "rooms" would replace them).
TEST(RunConfig, PrintsAPartitionerOnlyWhenOneWasNamed) {
  const RunConfig unnamed = RunConfig::fromOverrides({});
  EXPECT_FALSE(unnamed.partitionerNamed());
  EXPECT_THAT(unnamed.toToml(), Not(HasSubstr("[partitioner]\n")));
  EXPECT_FALSE(parseRunConfig(unnamed.toToml(), "printed.toml").partitionerNamed());
  const RunConfig named = RunConfig::fromOverrides({"partitioner.name=rooms"});
  EXPECT_TRUE(named.partitionerNamed());
  EXPECT_THAT(named.toToml(), HasSubstr("[partitioner]\nname = \"rooms\"\n"));
  const RunConfig back = parseRunConfig(named.toToml(), "printed.toml");
  EXPECT_TRUE(back.partitionerNamed());
  EXPECT_EQ(back.partitioner.name, "rooms");
}

TEST(RunConfig, ReadsSectionsAndPluginParameters) {
  test::PluginFolder folder;
  RunConfig c = parseRunConfig(
      "[solver]\nname = \"fixture\"\ntimeout = 2.5\nanswer = 7\nratio = 1\n\n[run]\nsteps = 50\nout = \"x\"\n",
      "run.toml");
  EXPECT_EQ(c.solver.name, "fixture");
  EXPECT_EQ(c.solver.location.str(), "run.toml:2:8");
  EXPECT_EQ(c.solve.getReal("timeout"), 2.5);
  EXPECT_EQ(c.solver.values.getInt("answer"), 7);
  EXPECT_EQ(c.solver.values.getReal("ratio"), 1.0);  // an integer where a real is declared
  EXPECT_EQ(c.run.getInt("steps"), 50);
  EXPECT_EQ(c.run.getString("out"), "x");
  EXPECT_EQ(c.termination().timeLimitSeconds, 2.5);

  auto solver = c.makeSolver();
  EXPECT_EQ(solver->info().name, "fixture");
  EXPECT_EQ(solver->params().getInt("answer"), 7);
  EXPECT_EQ(solver->params().getString("fail"), "none");  // the default filled in
}

TEST(RunConfig, ACommandLinePluginWinsAndSetIsCheckedAgainstIt) {
  test::PluginFolder folder;
  // `semap --set solver.answer=9 solve F --solver fixture` with a config for sarsop
  const std::string file = "[solver]\nname = \"sarsop\"\nmax_beliefs = 5\ntimeout = 3\n";
  PluginChoices flags;
  flags.solver = "fixture";
  RunConfig c = parseRunConfig(file, "run.toml", {"solver.answer=9"}, flags);
  EXPECT_EQ(c.solver.name, "fixture");
  EXPECT_EQ(c.solver.values.getInt("answer"), 9) << "--set is for the plugin the flag chose";
  EXPECT_FALSE(c.solver.values.has("max_beliefs")) << "the file's values were for sarsop";
  EXPECT_EQ(c.solve.getReal("timeout"), 3.0) << "general keys stay";
  // the flag wins over --set solver.name as well
  EXPECT_EQ(parseRunConfig("", "run.toml", {"solver.name=nosuch"}, flags).solver.name, "fixture");
  // a --set key the chosen plugin does not declare names that plugin
  try {
    parseRunConfig(file, "run.toml", {"solver.max_beliefs=100"}, flags);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown key 'max_beliefs' for solver plugin 'fixture'"));
  }
  // the flag naming the file's own plugin keeps the file's values
  RunConfig same = parseRunConfig("[solver]\nname = \"fixture\"\nanswer = 7\n", "run.toml", {}, flags);
  EXPECT_EQ(same.solver.values.getInt("answer"), 7);
}

TEST(RunConfig, OverridesWinAndAreChecked) {
  test::PluginFolder folder;
  RunConfig c = parseRunConfig("[solver]\nname = \"fixture\"\nanswer = 7\n", "run.toml",
                               {"solver.answer=9", "solver.timeout=inf", "run.runs=3", "solver.verbose=true"});
  EXPECT_EQ(c.solver.values.getInt("answer"), 9);
  EXPECT_TRUE(std::isinf(c.solve.getReal("timeout")));
  EXPECT_TRUE(c.solver.values.getBool("verbose"));
  EXPECT_EQ(c.run.getInt("runs"), 3);
  RunConfig o = RunConfig::fromOverrides({"solver.name=fixture", "solver.fail=std"});
  EXPECT_EQ(o.solver.name, "fixture");
  EXPECT_EQ(o.solver.values.getString("fail"), "std");
  // quotes are optional in --set, a plugin's name included (audit R: '"fixture"' was no plugin)
  for (const char* quoted : {"solver.name=\"fixture\"", "solver.name='fixture'"})
    EXPECT_EQ(RunConfig::fromOverrides({quoted, "solver.fail=\"std\""}).solver.name, "fixture") << quoted;
  // toToml writes the effective configuration; the solver and run parts read back the same
  std::string toml = c.toToml();
  EXPECT_THAT(toml, HasSubstr("[inference]\nname = \"exact\"\n"));
  std::string solverAndRun = toml.substr(0, toml.find("[inference]")) + toml.substr(toml.find("[run]"));
  RunConfig back = parseRunConfig(solverAndRun, "again.toml");
  EXPECT_EQ(back.solver.values.getInt("answer"), 9);
  EXPECT_TRUE(std::isinf(back.solve.getReal("timeout")));
  EXPECT_EQ(back.run.getInt("runs"), 3);
}

TEST(RunConfig, UnknownPluginWithDidYouMean) {
  test::PluginFolder folder;
  std::string msg = refusal("[solver]\nname = \"fixtur\"\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:2:8: error: no solver plugin named 'fixtur'"));
  EXPECT_THAT(msg, HasSubstr("hint: did you mean 'fixture'?"));
  EXPECT_THAT(msg, HasSubstr("  name = \"fixtur\"\n         ^"));
  msg = refusal("", {"solver.name=fixtre"});
  EXPECT_THAT(msg, HasSubstr("--set solver.name=fixtre: error: no solver plugin named 'fixtre'"));
}

TEST(RunConfig, UnknownKeysSectionsAndBadSyntax) {
  test::PluginFolder folder;
  std::string msg = refusal("[solver]\nname = \"fixture\"\nanswr = 3\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:3:1: error: unknown key 'answr' for solver plugin 'fixture'"));
  EXPECT_THAT(msg, HasSubstr("did you mean 'answer'?"));
  msg = refusal("[run]\nstep = 3\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:2:1: error: unknown key 'step' for section [run]"));
  EXPECT_THAT(msg, HasSubstr("did you mean 'steps'?"));
  msg = refusal("[sovler]\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:1:2: error: unknown section 'sovler'"));
  EXPECT_THAT(msg, HasSubstr("did you mean 'solver'?"));
  // an unknown section does not hide the file's other problems (audit M)
  msg = refusal("[bogus]\nx = 1\n[run]\nruns = 0\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:1:2: error: unknown section 'bogus'"));
  EXPECT_THAT(msg, HasSubstr("run.toml:4:8: error: parameter 'runs' = 0 is out of range"));
  msg = refusal("[run]\nsteps = = 3\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:2:"));
  msg = refusal("", {"solver.timeout"});
  EXPECT_THAT(msg, HasSubstr("expected section.key=value"));
}

TEST(RunConfig, WrongTypesAndRangesPointAtTheValue) {
  test::PluginFolder folder;
  std::string msg = refusal("[solver]\nname = \"fixture\"\nanswer = 101\nratio = \"half\"\nverbose = [1]\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:3:10: error: plugin 'fixture': parameter 'answer' = 101 is out of range [0, 100]"));
  EXPECT_THAT(msg, HasSubstr("run.toml:4:9: error: plugin 'fixture': parameter 'ratio' expects a real number, got the string \"half\""));
  EXPECT_THAT(msg, HasSubstr("run.toml:5:11: error: plugin 'fixture': parameter 'verbose' expects a bool value, got an array"));
  msg = refusal("[solver]\ntimeout = -1\n[run]\nruns = 0\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:2:11: error: parameter 'timeout' = -1.0 is not a time limit"));
  EXPECT_THAT(msg, HasSubstr("run.toml:4:8: error: parameter 'runs' = 0 is out of range [1, 1000000]"));
  msg = refusal("[solver]\nname = \"fixture\"\nfail = \"sd\"\n");
  EXPECT_THAT(msg, HasSubstr("did you mean 'std'?"));
  msg = refusal("", {"run.steps=many"});
  EXPECT_THAT(msg, HasSubstr("--set run.steps=many: error: parameter 'steps' expects an integer, got 'many'"));
}

// A string may hold a control character through a TOML escape; a path with a
// NUL was cut there by the system, and the printed configuration did not
// read back (found by fuzzing).
TEST(RunConfig, AStringWithAControlCharacterIsRefusedAtTheValue) {
  std::string msg = refusal("[run]\nout = \"runs/a\\u0000b\"\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:2:7: error: parameter 'out' expects a string value, got a string holding a "
                             "control character (U+0000 at character 7)"));
  msg = refusal("", {std::string("run.out=a\x1b[31mb")});
  EXPECT_THAT(msg, HasSubstr("the value holds a control character (U+001B at character 2)"));
  EXPECT_EQ(msg.find('\x1b'), std::string::npos) << "rendered raw";
}

TEST(RunConfig, LoadsAFileAndNamesIt) {
  test::PluginFolder folder;
  std::filesystem::path path = folder.dir / "run.toml";
  std::ofstream(path) << "[run]\nsteps = 12\n";
  EXPECT_EQ(loadRunConfig(path.string()).run.getInt("steps"), 12);
  EXPECT_EQ(runConfigFor("", {"run.steps=4"}).run.getInt("steps"), 4);
  try {
    loadRunConfig((folder.dir / "missing.toml").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing.toml: cannot open file"));
  }
}

TEST(RunConfig, AKeyOfAnotherPluginNamesItsOwnerAndErrorsFollowTheFile) {
  // the plugins of this build (SEMAP_PLUGIN_PATH under ctest): pbvi declares max_beliefs, sarsop does not
  const auto found = discoverPlugins();
  if (std::none_of(found.begin(), found.end(), [](const PluginManifest& m) { return m.name == "pbvi"; }))
    GTEST_SKIP() << "the pbvi and sarsop plugins are not on SEMAP_PLUGIN_PATH";
  std::string msg = refusal("[solver]\nname = \"sarsop\"\nmax_beliefs = 10\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:3:1: error: unknown key 'max_beliefs' for solver plugin 'sarsop'"));
  EXPECT_THAT(msg, HasSubstr("hint: 'max_beliefs' is a parameter of solver plugin 'pbvi', not of 'sarsop'"));
  EXPECT_EQ(msg.find("precision"), msg.rfind("precision")) << "a key both general and sarsop's is listed once: " << msg;
  msg = refusal("[partitioner]\nmax_placements = 3\n");  // no name: the default plugin, rooms
  EXPECT_THAT(msg, HasSubstr("'max_placements' is a parameter of partitioner plugin 'cluster', not of 'rooms'"));
  // toml++ walks a table by key: the errors came in key order, not the file's
  msg = refusal("[solver]\ntimeout = -1\nmax_iterations = 2.5\n[run]\nruns = 0\n");
  ASSERT_NE(msg.find("run.toml:2:"), std::string::npos) << msg;
  EXPECT_LT(msg.find("run.toml:2:"), msg.find("run.toml:3:")) << msg;
  EXPECT_LT(msg.find("run.toml:3:"), msg.find("run.toml:5:")) << msg;
  // an unknown section is found while reading, the values after: still in the file's order (audit R)
  msg = refusal("[solver]\ntimeout = -1\n[bogus]\nx = 1\n[run]\nruns = 0\n");
  ASSERT_NE(msg.find("run.toml:3:2: error: unknown section 'bogus'"), std::string::npos) << msg;
  EXPECT_LT(msg.find("run.toml:2:"), msg.find("run.toml:3:")) << msg;
  EXPECT_LT(msg.find("run.toml:3:"), msg.find("run.toml:6:")) << msg;
}

TEST(RunConfig, AZeroTimeoutIsRefusedNotNoLimit) {
  // 0 once meant "no limit" silently; `semap solve --timeout 0` is refused, and so is this
  const std::string file = refusal("[solver]\ntimeout = 0\n");
  EXPECT_THAT(file, HasSubstr("run.toml:2:11: error: parameter 'timeout' = 0.0 is not a time limit"));
  EXPECT_THAT(file, HasSubstr("or inf for no limit"));
  EXPECT_THAT(refusal("", {"solver.timeout=0"}), HasSubstr("is not a time limit"));
  // negative values too, not "out of range [0, inf]", which would admit 0
  EXPECT_THAT(refusal("", {"solver.timeout=-2"}), HasSubstr("'timeout' = -2.0 is not a time limit"));
  EXPECT_THAT(refusal("", {"solver.timeout=-2"}), Not(HasSubstr("out of range")));
  EXPECT_TRUE(std::isinf(RunConfig::fromOverrides({"solver.timeout=inf"}).termination().timeLimitSeconds));
  EXPECT_EQ(RunConfig::fromOverrides({"solver.timeout=0.5"}).termination().timeLimitSeconds, 0.5);
}

TEST(RunConfig, AMisspeltGeneralKeyIsReportedWithAnUnknownPluginName) {
  // docs/run-config.md: every error at once; the general key's used to wait until the name was fixed
  test::PluginFolder folder;
  const std::string msg = refusal("[solver]\nname = \"fixtur\"\ntimout = 5\nanswer = 3\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:2:8: error: no solver plugin named 'fixtur'"));
  EXPECT_THAT(msg, HasSubstr("run.toml:3:1: error: unknown key 'timout' in section [solver] (general keys: timeout, "
                             "precision, max_iterations, memory"));
  EXPECT_THAT(msg, HasSubstr("hint: did you mean 'timeout'?"));
  EXPECT_THAT(msg, Not(HasSubstr("'answer'"))) << "a key that may be the plugin's own is not judged";
  EXPECT_THAT(refusal("[solver]\nname = \"fixtur\"\n", {"solver.precison=1"}),
              HasSubstr("--set solver.precison=1: error: unknown key 'precison' in section [solver]"));
}

TEST(RunConfig, AnUnquotedStringGetsAHint) {
  const std::string msg = refusal("[solver]\nname = sarsop\n");
  EXPECT_THAT(msg, HasSubstr("run.toml:2:"));
  EXPECT_THAT(msg, HasSubstr("hint: quote strings: name = \"sarsop\""));
  EXPECT_THAT(refusal("[run]\nout = runs/x  # where\n"), HasSubstr("hint: quote strings: out = \"runs/x\""));
}

TEST(RunConfig, APluginNameInAnotherCaseOrCutShortGetsADidYouMean) {
  test::PluginFolder folder;
  EXPECT_THAT(refusal("", {"solver.name=FIXTURE"}),
              HasSubstr("hint: did you mean 'fixture'? (names are case-sensitive)"));
  EXPECT_THAT(refusal("", {"solver.name=fixt"}), HasSubstr("hint: did you mean 'fixture'?"));
  EXPECT_THAT(refusal("", {"solver.name=fix"}), HasSubstr("hint: did you mean 'fixture'?"));
  EXPECT_THAT(refusal("", {"solver.name=fi"}), Not(HasSubstr("did you mean"))) << "too short to mean anything";
}

TEST(RunConfig, RecordsWhereEachPluginValueWasSet) {
  test::PluginFolder folder;
  RunConfig c = parseRunConfig("[solver]\nname = \"fixture\"\nanswer = 7\n", "run.toml", {"solver.ratio=0.25"});
  EXPECT_EQ(c.solver.valueLocations.at("answer").str(), "run.toml:3:1");
  EXPECT_EQ(c.solver.valueLocations.at("ratio").str(), "--set solver.ratio=0.25");
  EXPECT_EQ(c.solver.valueLocations.count("timeout"), 0u) << "a general key is no plugin value";
}
