// Both backends through the real plugin loader, as the kernel uses them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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

namespace {

/// An in-process backend that answers 0.5 for every query, declares the
/// evidence capability only on request, and throws a PrecisionError on request.
class HalfBackend : public semap::InferenceBackend {
 public:
  explicit HalfBackend(bool evidence) : evidence_(evidence) {}
  semap::PluginInfo info() const override { return {"half", semap::Category::Inference, "1.0", "test"}; }
  semap::Capabilities capabilities() const override {
    semap::Capabilities c;
    c.evidence = evidence_;
    return c;
  }
  void prepare(const GroundProgram& program) override { queries_ = program.queries; }
  semap::InferenceResult marginals(const std::vector<EvidenceItem>&, bool) override {
    if (imprecise) throw semap::PrecisionError("too few samples");
    semap::InferenceResult r;
    for (const auto& q : queries_) r.marginals.push_back({q.name, 0.5, 0});
    r.evidenceProbability = pe;
    r.logEvidenceProbability = logPe;
    return r;
  }
  void setProbabilities(const std::vector<semap::logic::ProbabilityUpdate>&) override {}
  bool imprecise = false;
  double pe = 1.0;                                          // what it answers for P(e)
  double logPe = std::numeric_limits<double>::quiet_NaN();  // and for ln P(e)

 private:
  bool evidence_;
  std::vector<Query> queries_;
};

}  // namespace

// A backend that does not declare `evidence` would answer P(q) where P(q | e)
// is asked: the kernel refuses such a call, naming the plugin, and lets the
// calls without evidence through.
TEST(InferencePlugins, EvidenceIsRefusedToABackendWithoutTheCapability) {
  auto guarded = semap::guard(std::make_shared<HalfBackend>(false));
  GroundProgram gp = burglary();
  guarded->prepare(gp);
  try {
    guarded->marginals({}, true);
    FAIL() << "the program's evidence reached a backend without the capability";
  } catch (const semap::PluginError& e) {
    EXPECT_EQ(e.plugin(), "half");
    EXPECT_NE(std::string(e.what()).find("evidence capability"), std::string::npos) << e.what();
  }
  EXPECT_THROW(guarded->marginals({EvidenceItem{gp.queries[0].literal, true}}, false), semap::PluginError);
  EXPECT_EQ(guarded->marginals({}, false).marginals.size(), 2u) << "no evidence asked, none refused";
  auto capable = semap::guard(std::make_shared<HalfBackend>(true));
  capable->prepare(gp);
  EXPECT_EQ(capable->marginals({}, true).marginals.size(), 2u);
}

// A PrecisionError crosses the plugin boundary as itself (callers such as the
// coordinator's global update tell it apart from other ModelErrors), with the
// plugin's name in front.
TEST(InferencePlugins, APrecisionErrorKeepsItsTypeThroughTheGuard) {
  auto inner = std::make_shared<HalfBackend>(true);
  inner->imprecise = true;
  auto guarded = semap::guard(inner);
  guarded->prepare(burglary());
  try {
    guarded->marginals({}, true);
    FAIL() << "nothing thrown";
  } catch (const semap::PrecisionError& e) {
    EXPECT_NE(std::string(e.what()).find("plugin 'half': too few samples"), std::string::npos) << e.what();
  }
}

// ln P(e) crosses the boundary beside P(e): a backend that gives only P(e)
// (as plugins written before 2026-12-25 did) gets its logarithm from the
// guard; one whose two numbers disagree, or that says P(e) > 1, is refused.
TEST(InferencePlugins, TheGuardKeepsTheLogOfTheEvidenceProbabilityTrue) {
  auto inner = std::make_shared<HalfBackend>(true);
  auto guarded = semap::guard(inner);
  guarded->prepare(burglary());
  inner->pe = 0.25;
  EXPECT_DOUBLE_EQ(guarded->marginals({}, true).logEvidenceProbability, std::log(0.25)) << "filled in";
  inner->logPe = std::log(0.25);
  EXPECT_DOUBLE_EQ(guarded->marginals({}, true).logEvidenceProbability, std::log(0.25));
  inner->pe = 0;  // below the double range: only the logarithm says how small
  inner->logPe = -2000;
  EXPECT_EQ(guarded->marginals({}, true).logEvidenceProbability, -2000);
  for (const auto& [pe, logPe] : std::vector<std::pair<double, double>>{
           {0.25, std::log(0.5)}, {0, -10}, {1.5, std::log(1.5)}, {0.5, std::nan("")}, {0.5, 0.1}}) {
    inner->pe = pe;
    inner->logPe = logPe;
    if (std::isnan(logPe)) inner->pe = std::nan("");
    try {
      guarded->marginals({}, true);
      ADD_FAILURE() << "P(e) = " << inner->pe << ", ln P(e) = " << logPe << " accepted";
    } catch (const semap::PluginError& e) {
      EXPECT_NE(std::string(e.what()).find("P(evidence)"), std::string::npos) << e.what();
    }
  }
}
