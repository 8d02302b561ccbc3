// Golden files (the apartment's world model, a bad file's rendered
// diagnostics) and `semap check` exit codes through the real program.
// Regenerate the golden files with SEMAP_UPDATE_GOLDEN=1.

#include <gtest/gtest.h>

#include <cstdio>
#include <iostream>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "semap/dsl/loader.hpp"

namespace {

const std::string kSource = SEMAP_SOURCE_DIR;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Replaces every occurrence of the source folder so golden files do not depend on the checkout.
std::string relative(std::string text) {
  const std::string prefix = kSource + "/";
  for (size_t pos; (pos = text.find(prefix)) != std::string::npos;) text.erase(pos, prefix.size());
  return text;
}

void compareGolden(const std::string& actual, const std::string& goldenRelative) {
  const std::string path = kSource + "/" + goldenRelative;
  if (std::getenv("SEMAP_UPDATE_GOLDEN")) {
    std::ofstream(path) << actual;
    std::cout << "updated " << goldenRelative << "\n";
    return;
  }
  std::string expected = readFile(path);
  ASSERT_FALSE(expected.empty()) << "missing golden file " << goldenRelative;
  EXPECT_EQ(actual, expected) << "run with SEMAP_UPDATE_GOLDEN=1 to accept the new output";
}

TEST(DslGolden, ApartmentWorldModels) {
  for (const std::string name : {"static", "dynamic", "robustness", "carry"}) {
    semap::DiagnosticSink sink;
    auto w = semap::dsl::loadWorld(kSource + "/examples/apartment/" + name + ".world", sink);
    ASSERT_FALSE(sink.hasErrors()) << sink.renderToString();
    compareGolden(w.describe(), "tests/dsl/golden/" + name + ".txt");
  }
}

TEST(DslGolden, RenderedDiagnosticsOfABadFile) {
  semap::DiagnosticSink sink;
  semap::dsl::loadWorld(kSource + "/tests/dsl/bad/many_errors.world", sink);
  compareGolden(relative(sink.renderToString()), "tests/dsl/golden/many_errors.txt");
}

struct CliRun {
  int status = -1;
  std::string output;
};

CliRun runCli(const std::string& args) {
  // one file per test: ctest runs the tests of this file in parallel processes
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string out = std::string(SEMAP_BINARY_DIR) + "/semap_test_dsl_cli." + test->test_suite_name() + "." +
                          test->name() + ".out";
  std::string command = std::string("\"") + SEMAP_CLI + "\" " + args + " > \"" + out + "\" 2>&1";
  int raw = std::system(command.c_str());
  CliRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.output = readFile(out);
  std::remove(out.c_str());
  return r;
}

TEST(SemapCheck, GoodFileExitsZeroWithASummary) {
  CliRun r = runCli("check " + kSource + "/examples/apartment/dynamic.world");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("apartment: 4 rooms, 8 placements, 3 connections, 3 objects, partitions by rooms (4)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("scenario 'dynamic' (260 steps, 4 moves"), std::string::npos) << r.output;
}

TEST(SemapCheck, TheRoomsExampleIsCleanAndHasTheSizesItsHeaderGives) {
  // examples/rooms/rooms.world backs the solver benchmark of docs/solvers.md
  const std::string file = kSource + "/examples/rooms/rooms.world";
  CliRun check = runCli("check " + file);
  EXPECT_EQ(check.status, 0) << check.output;
  EXPECT_EQ(check.output.find("warning"), std::string::npos) << check.output;
  CliRun stats = runCli("stats " + file);
  EXPECT_EQ(stats.status, 0) << stats.output;
  for (const std::string row :
       {"study                   72", "workshop               648", "kitchen               5832",
        "pantry                 500", "office               14406"}) {
    EXPECT_NE(stats.output.find(row), std::string::npos) << row << "\n" << stats.output;
  }
}

TEST(SemapCheck, ScenarioSelection) {
  CliRun r = runCli("check --scenario fig4h " + kSource + "/examples/apartment/carry.world");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("objective task carry cocacola next_to pringles"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("scenario 'fig4h'"), std::string::npos) << r.output;
}

TEST(SemapCheck, BadFileExitsOneWithEveryDiagnostic) {
  CliRun r = runCli("check " + kSource + "/tests/dsl/bad/many_errors.world");
  EXPECT_EQ(r.status, 1) << r.output;
  std::string out = relative(r.output);
  EXPECT_NE(out.find("tests/dsl/bad/many_errors.world:3:20: error: unknown room 'kitchn'"), std::string::npos) << out;
  EXPECT_NE(out.find("hint: did you mean 'kitchen'?"), std::string::npos) << out;
  EXPECT_NE(out.find("^~~~~~"), std::string::npos) << out;  // the caret under the name
  EXPECT_NE(out.find("4 errors"), std::string::npos) << out;
}

TEST(SemapCheck, MissingFileAndSyntaxError) {
  // a file named on the command line that is not there is bad usage, as for every command
  CliRun missing = runCli("check /nonexistent.world");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("File does not exist: /nonexistent.world"), std::string::npos) << missing.output;
  CliRun r = runCli("check " + kSource + "/tests/dsl/bad/syntax_keyword_typo.world");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("did you mean 'room'?"), std::string::npos) << r.output;
  EXPECT_EQ(runCli("check").status, 2);  // usage
}

}  // namespace
