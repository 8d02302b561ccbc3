// Both backends through the real plugin loader, as the kernel uses them.
#include <gtest/gtest.h>

#include <memory>

#include "semap/core/error.hpp"
#include "semap/plugin/loader.hpp"

using semap::logic::EvidenceItem;
using semap::logic::GroundProgram;
using semap::logic::Literal;
using semap::logic::Query;

namespace {

std::shared_ptr<semap::InferenceBackend> load(const std::string& file) {
  auto plugin = semap::loadPluginFile(std::string(SEMAP_PLUGIN_DIR) + "/" + file);
  auto backend = std::dynamic_pointer_cast<semap::InferenceBackend>(plugin);
  if (!backend) throw semap::Error(file + " is not an inference backend");
  return backend;
}

GroundProgram burglary() {
  // 0.1::burglary. 0.2::earthquake. alarm :- burglary. alarm :- earthquake.
  // evidence(alarm). query(burglary).
  GroundProgram gp;
  const Literal b = gp.addFact("burglary", 0.1);
  const Literal e = gp.addFact("earthquake", 0.2);
  const Literal alarm = gp.addOr({b, e}, "alarm");
  gp.queries = {Query{"burglary", b}, Query{"earthquake", e}};
  gp.evidence = {EvidenceItem{alarm, true}};
  return gp;
}

}  // namespace

TEST(InferencePlugins, ExactLoadsAndAnswers) {
  auto exact = load("libsemap-exact.so");
  EXPECT_EQ(exact->info().name, "exact");
  EXPECT_TRUE(exact->capabilities().exact);
  EXPECT_TRUE(exact->capabilities().incremental);
  exact->configure(semap::ParamSet(exact->parameters()));
  exact->prepare(burglary());
  const double pe = 1 - 0.9 * 0.8;
  auto r = exact->marginals({});
  EXPECT_NEAR(r.marginals[0].probability, 0.1 / pe, 1e-12);
  EXPECT_NEAR(r.marginals[1].probability, 0.2 / pe, 1e-12);
  exact->setProbabilities({{0, 0.5}});
  r = exact->marginals({});
  EXPECT_NEAR(r.marginals[0].probability, 0.5 / (1 - 0.5 * 0.8), 1e-12);
  EXPECT_THROW(exact->marginals({EvidenceItem{4, false}, EvidenceItem{2, true}}), semap::ModelError);
}

TEST(InferencePlugins, SamplingLoadsAndAnswers) {
  auto sampling = load("libsemap-sampling.so");
  EXPECT_EQ(sampling->info().name, "sampling");
  EXPECT_TRUE(sampling->capabilities().parallel);
  sampling->configure(semap::ParamSet(sampling->parameters()));
  sampling->setSeed(1);
  sampling->prepare(burglary());
  const auto r = sampling->marginals({});
  const double pe = 1 - 0.9 * 0.8;
  EXPECT_NEAR(r.marginals[0].probability, 0.1 / pe, 4 * r.marginals[0].standardError);
  EXPECT_GT(r.marginals[0].standardError, 0);
}
