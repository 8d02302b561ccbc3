// Every corpus program that ProbLog2 answers, through both inference-backend
// plugins: the exact backend (each of its compilers) within 1e-6 of
// ProbLog2's answer, the sampling backend within 4 of its own standard
// errors (issue 4's corpus check).

#include <gtest/gtest.h>

#include <filesystem>

#include "corpus_util.hpp"
#include "semap/plugin/loader.hpp"

namespace semap::logic {
namespace {

using testing::canonicalName;
using testing::readTsv;

const std::string kCorpus = std::string(SEMAP_SHARED_DIR) + "/problog";

std::vector<std::string> answeredFiles() {
  std::set<std::string> files;
  for (const auto& row : readTsv(kCorpus + "/expected.tsv"))
    if (row.size() >= 3 && row[0] != "file") files.insert(row[0]);
  return {files.begin(), files.end()};
}

// "exact", "exact/obdd", "exact/ddnnf" (the exact plugin with that compiler), "sampling"
std::shared_ptr<InferenceBackend> backendPlugin(const std::string& config, uint64_t seed) {
  const std::string name = config.substr(0, config.find('/'));
  const std::string path = std::string(SEMAP_PLUGIN_DIR) + "/libsemap-" + name + ".so";
  if (!std::filesystem::exists(path)) return nullptr;
  auto b = std::dynamic_pointer_cast<InferenceBackend>(loadPluginFile(path));
  if (b) {
    ParamSet params(b->parameters());
    if (config.find('/') != std::string::npos) params.set("compiler", config.substr(config.find('/') + 1));
    b->configure(params);
    b->setSeed(seed);
  }
  return b;
}

class CorpusBackends : public ::testing::TestWithParam<std::string> {};

TEST_P(CorpusBackends, ExactAndSamplingAgreeWithProblog2) {
  const std::string file = GetParam();
  std::map<std::string, double> expected;
  for (const auto& row : readTsv(kCorpus + "/expected.tsv"))
    if (row.size() >= 3 && row[0] == file) expected[canonicalName(row[1])] = std::stod(row[2]);
  Program program;
  DiagnosticSink sink;
  ASSERT_TRUE(program.loadFile(kCorpus + "/" + file, sink)) << sink.renderToString();
  GroundProgram gp = program.ground();
  const uint64_t seed = 20261213;
  for (const std::string backend : {"exact", "exact/obdd", "exact/ddnnf", "sampling"}) {
    auto b = backendPlugin(backend, seed);
    if (!b) GTEST_SKIP() << "plugin " << backend << " not built";
    InferenceResult r;
    try {
      r = evaluate(gp, *b);
    } catch (const ModelError& e) {
      // rejection sampling may accept no sample when the evidence is unlikely
      if (backend == "sampling") {
        ADD_FAILURE() << file << ": sampling failed (seed " << seed << "): " << e.what();
        continue;
      }
      throw;
    }
    for (const auto& m : r.marginals) {
      auto it = expected.find(canonicalName(m.query));
      if (it == expected.end()) continue;
      if (backend != "sampling") {
        EXPECT_NEAR(m.probability, it->second, 1e-6) << file << ": " << m.query << " (" << backend << ")";
      } else {
        EXPECT_NEAR(m.probability, it->second, 4 * m.standardError + 1e-9)
            << file << ": " << m.query << " (sampling, seed " << seed << ", se " << m.standardError << ")";
      }
    }
  }
}

std::string testName(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param.substr(0, info.param.size() - 3);
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Problog2, CorpusBackends, ::testing::ValuesIn(answeredFiles()), testName);

}  // namespace
}  // namespace semap::logic
