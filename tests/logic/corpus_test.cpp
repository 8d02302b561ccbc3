// Every program of ProbLog2's own test corpus (../shared/problog/*.pl):
// grounded by the engine, evaluated by brute-force enumeration (or by the
// exact plugin when the program has too many facts), compared with
// ProbLog2's answers within 1e-6; the error programs must raise ProbLog2's
// error class.

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "corpus_util.hpp"

namespace semap::logic {
namespace {

using testing::bruteForce;
using testing::canonicalName;
using testing::readTsv;

const std::string kCorpus = std::string(SEMAP_SHARED_DIR) + "/problog";

std::vector<std::string> corpusFiles() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(kCorpus))
    if (e.path().extension() == ".pl") files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}

class Corpus : public ::testing::TestWithParam<std::string> {};

TEST_P(Corpus, MatchesProblog2) {
  const std::string file = GetParam();
  std::map<std::string, double> expected;
  std::vector<std::string> order;
  for (const auto& row : readTsv(kCorpus + "/expected.tsv")) {
    if (row.size() >= 3 && row[0] == file) {
      std::string k = canonicalName(row[1]);
      if (!expected.count(k)) order.push_back(k);
      expected[k] = std::stod(row[2]);
    }
  }
  std::string errorKind;
  for (const auto& row : readTsv(kCorpus + "/expected_errors.tsv"))
    if (row.size() >= 2 && row[0] == file) errorKind = row[1];

  Program program;
  DiagnosticSink sink;
  bool loaded = program.loadFile(kCorpus + "/" + file, sink);
  ASSERT_TRUE(loaded) << sink.renderToString();
  if (!errorKind.empty()) {
    try {
      program.ground();
      FAIL() << file << ": expected the error " << errorKind << ", but grounding succeeded";
    } catch (const LogicError& e) {
      EXPECT_EQ(e.kind(), errorKind) << e.what();
    }
    return;
  }
  GroundProgram gp;
  try {
    gp = program.ground();
  } catch (const LogicError& e) {
    FAIL() << file << ": " << e.what();
  }
  ASSERT_NO_THROW(gp.validate());
  std::vector<double> probs;
  if (testing::worldBits(gp) <= 22) {
    probs = bruteForce(gp);
  } else {
    auto exact = testing::exactPlugin();
    if (!exact) GTEST_SKIP() << file << ": " << gp.facts.size() << " facts, too many to enumerate and no exact plugin";
    auto r = evaluate(gp, *exact);
    for (const auto& m : r.marginals) probs.push_back(m.probability);
  }
  std::map<std::string, double> got;
  for (size_t q = 0; q < gp.queries.size(); ++q) got[canonicalName(gp.queries[q].name)] = probs[q];
  for (const std::string& k : order) {
    auto it = got.find(k);
    double p = it == got.end() ? 0.0 : it->second;
    EXPECT_NEAR(p, expected[k], 1e-6) << file << ": query " << k << (it == got.end() ? " (not produced)" : "");
  }
}

std::string testName(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param.substr(0, info.param.size() - 3);
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Problog2, Corpus, ::testing::ValuesIn(corpusFiles()), testName);

}  // namespace
}  // namespace semap::logic
