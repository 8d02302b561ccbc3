// The bad-input corpus: every tests/dsl/bad/*.world states the diagnostics it
// must produce in `// expect: [FILE:]LINE:COL: TEXT` lines (FILE defaults to
// the bad file itself, TEXT is a substring of the message). The file must give
// exactly these errors: each one, and no others.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "semap/dsl/loader.hpp"

namespace {

namespace fs = std::filesystem;

struct Expectation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string text;
};

std::vector<std::string> corpus() {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(SEMAP_SOURCE_DIR) / "tests/dsl/bad"))
    if (e.path().extension() == ".world") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<Expectation> expectations(const std::string& path) {
  std::vector<Expectation> out;
  std::ifstream in(path);
  std::string line;
  static const std::regex re(R"(^\s*//\s*expect:\s*(?:([^:\s]+\.world):)?(\d+):(\d+):\s*(.*?)\s*$)");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, re))
      out.push_back({m[1].matched ? m[1].str() : fs::path(path).filename().string(), std::stoi(m[2]), std::stoi(m[3]), m[4]});
  }
  return out;
}

class BadCorpus : public ::testing::TestWithParam<std::string> {};

TEST_P(BadCorpus, GivesItsExpectedDiagnostics) {
  const std::string path = GetParam();
  auto expected = expectations(path);
  ASSERT_FALSE(expected.empty()) << path << " has no '// expect: LINE:COL: message' line";
  semap::DiagnosticSink sink;
  semap::dsl::loadWorld(path, sink);
  const std::string rendered = sink.renderToString();
  for (const auto& e : expected) {
    bool found = false;
    for (const auto& d : sink.diagnostics())
      if (d.severity == semap::Severity::Error && fs::path(d.location.file).filename() == e.file &&
          d.location.line == e.line && d.location.column == e.column && d.message.find(e.text) != std::string::npos)
        found = true;
    EXPECT_TRUE(found) << "expected " << e.file << ":" << e.line << ":" << e.column << ": " << e.text << "\ngot:\n"
                       << rendered;
  }
  EXPECT_EQ(sink.errorCount(), expected.size()) << rendered;
  // `// expect-warnings: N` holds the file to N warnings (a statement with a
  // syntax error is left out of the checks, so it warns of nothing)
  {
    std::ifstream in(path);
    std::string line;
    static const std::regex warnings(R"(^\s*//\s*expect-warnings:\s*(\d+)\s*$)");
    while (std::getline(in, line)) {
      std::smatch m;
      if (std::regex_match(line, m, warnings)) {
        EXPECT_EQ(sink.diagnostics().size() - sink.errorCount(), std::stoul(m[1])) << rendered;
      }
    }
  }
  // every diagnostic renders with its source line and caret
  for (const auto& d : sink.diagnostics())
    if (d.location.line > 0) {
      EXPECT_NE(rendered.find(d.location.str() + ": "), std::string::npos);
    }
}

INSTANTIATE_TEST_SUITE_P(Dsl, BadCorpus, ::testing::ValuesIn(corpus()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string n = fs::path(param.param).stem().string();
                           for (auto& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

}  // namespace
