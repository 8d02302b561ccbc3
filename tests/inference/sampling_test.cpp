// The sampling backend against the brute-force oracle: within 4 standard errors.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "oracle.hpp"
#include "sampling_backend.hpp"
#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"

using semap::ModelError;
using semap::inference::SamplingBackend;
using semap::logic::EvidenceItem;
using semap::logic::GroundProgram;
using semap::logic::Literal;
using semap::logic::Query;

namespace {

SamplingBackend makeSampler(const std::string& method, int64_t samples) {
  SamplingBackend b;
  semap::ParamSet ps(b.parameters());
  ps.set("method", method);
  ps.set("samples", samples);
  b.configure(ps);
  return b;
}

std::string dump(const GroundProgram& gp) {
  std::ostringstream os;
  gp.print(os);
  return os.str();
}

}  // namespace

TEST(Sampling, SimpleProgramWithinStandardErrors) {
  GroundProgram gp;
  const Literal a = gp.addFact("a", 0.3);
  const Literal b = gp.addFact("b", 0.6);
  const int g = gp.addGroup("ad");
  const Literal x = gp.addFact("x", 0.25, g);
  const Literal y = gp.addFact("y", 0.5, g);
  gp.queries = {Query{"or", gp.addOr({a, b})}, Query{"xy", gp.addAnd({x, y})}, Query{"x|y", gp.addOr({x, y})}};
  auto s = makeSampler("auto", 100000);
  s.setSeed(3);
  s.prepare(gp);
  const auto r = s.marginals({});
  EXPECT_EQ(r.samples, 100000u);
  EXPECT_NEAR(r.marginals[0].probability, 0.72, 4 * r.marginals[0].standardError);
  EXPECT_EQ(r.marginals[1].probability, 0.0);  // a group's facts are exclusive
  EXPECT_NEAR(r.marginals[2].probability, 0.75, 4 * r.marginals[2].standardError);
  EXPECT_GT(r.marginals[0].standardError, 0.0);
  EXPECT_LT(r.marginals[0].standardError, 0.002);
}

TEST(Sampling, DeterministicUnderSeedAndSerialEqualsParallel) {
  semap::Rng rng = semap::Seeder(9).stream("program");
  const GroundProgram gp = semap::testing::randomProgram(rng, 7, 2, 16);
  auto run = [&](uint64_t seed, int threads) {
    semap::parallel::setThreads(threads);
    auto s = makeSampler("auto", 50000);
    s.setSeed(seed);
    s.prepare(gp);
    try {
      auto r = s.marginals({}, false);
      semap::parallel::setThreads(0);
      return r;
    } catch (...) {
      semap::parallel::setThreads(0);
      throw;
    }
  };
  const auto a = run(11, 1), b = run(11, 2), c = run(11, 0), d = run(12, 0);
  bool differs = false;
  for (size_t q = 0; q < gp.queries.size(); ++q) {
    EXPECT_EQ(a.marginals[q].probability, b.marginals[q].probability);
    EXPECT_EQ(a.marginals[q].probability, c.marginals[q].probability);
    differs = differs || a.marginals[q].probability != d.marginals[q].probability;
  }
  EXPECT_EQ(a.samples, c.samples);
  bool nontrivial = false;
  for (const auto& m : a.marginals) nontrivial = nontrivial || (m.probability > 0 && m.probability < 1);
  if (nontrivial) {
    EXPECT_TRUE(differs) << "another seed should give other samples";
  }
}

TEST(Sampling, LikelihoodWeightingClampsFactEvidence) {
  // evidence on a rare fact: rejection accepts about 1% of the worlds,
  // likelihood weighting all of them, with the same answer
  GroundProgram gp;
  const Literal rare = gp.addFact("rare", 0.01);
  const Literal b = gp.addFact("b", 0.4);
  const Literal c = gp.addFact("c", 0.7);
  const Literal q = gp.addOr({gp.addAnd({rare, b}), c});
  gp.queries = {Query{"q", q}};
  gp.evidence = {EvidenceItem{gp.addAnd({rare, -b}), false}, EvidenceItem{rare, true}};
  // the evidence (rare, and not (rare and not b)) implies b, so q holds
  auto lw = makeSampler("likelihood", 20000);
  lw.prepare(gp);
  const auto r1 = lw.marginals({});
  EXPECT_EQ(r1.marginals[0].probability, 1.0);
  EXPECT_NEAR(r1.evidenceProbability, 0.01 * 0.4, 0.01 * 0.4 * 0.05);
  auto rej = makeSampler("rejection", 20000);
  rej.prepare(gp);
  const auto r2 = rej.marginals({});
  EXPECT_LT(r2.samples, 200u);
  EXPECT_GT(r1.samples, 7000u);  // rare is clamped; only "b" (0.4) is left to reject on
}

TEST(Sampling, ZeroProbabilityEvidenceIsAModelError) {
  GroundProgram gp;
  const Literal a = gp.addFact("a", 0.0);
  const Literal b = gp.addFact("b", 0.5);
  const int g = gp.addGroup("ad");
  const Literal x = gp.addFact("x", 0.5, g);
  const Literal y = gp.addFact("y", 0.5, g);
  const Literal aOrB = gp.addOr({a, b});
  gp.queries = {Query{"b", b}};
  for (const char* method : {"likelihood", "rejection"}) {
    auto s = makeSampler(method, 2000);
    s.prepare(gp);
    EXPECT_THROW(s.marginals({EvidenceItem{a, true}}), ModelError) << method;
    EXPECT_THROW(s.marginals({EvidenceItem{aOrB, true}, EvidenceItem{b, false}}), ModelError) << method;
    EXPECT_THROW(s.marginals({EvidenceItem{x, true}, EvidenceItem{y, true}}), ModelError) << method;
    EXPECT_THROW(s.marginals({EvidenceItem{x, false}, EvidenceItem{y, false}}), ModelError) << method;
    EXPECT_NO_THROW(s.marginals({EvidenceItem{x, false}})) << method;
  }
}

// Random programs: sampling (both methods) lies within 4 standard errors of
// the enumerated answer whenever the evidence is not too unlikely.
TEST(Sampling, AgreesWithEnumerationOnRandomPrograms) {
  const uint64_t root = 424242;
  int compared = 0;
  for (uint64_t i = 0; i < 120; ++i) {
    semap::Rng rng = semap::Seeder(root).stream("random-program", i);
    const GroundProgram gp = semap::testing::randomProgram(rng);
    const auto oracle = semap::testing::enumerateWorlds(gp, gp.evidence);
    for (const char* method : {"likelihood", "rejection"}) {
      SCOPED_TRACE("seed " + std::to_string(root) + " program " + std::to_string(i) + " method " + method + "\n" +
                   dump(gp));
      auto s = makeSampler(method, 20000);
      s.setSeed(i);
      s.prepare(gp);
      if (oracle.evidence == 0) {
        EXPECT_THROW(s.marginals({}), ModelError);
        continue;
      }
      if (oracle.evidence < 0.02) continue;  // too few accepted worlds for a meaningful check
      const auto r = s.marginals({});
      EXPECT_NEAR(r.evidenceProbability, oracle.evidence, 0.05 + 0.05 * oracle.evidence);
      for (size_t q = 0; q < gp.queries.size(); ++q) {
        const double p = oracle.conditional(q);
        EXPECT_LE(std::fabs(r.marginals[q].probability - p), 4 * r.marginals[q].standardError + 1e-12)
            << "query " << q << " exact " << p << " sampled " << r.marginals[q].probability << " se "
            << r.marginals[q].standardError;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 300);
}

TEST(Sampling, SetProbabilitiesTakesEffect) {
  GroundProgram gp;
  const Literal a = gp.addFact("a", 0.1);
  gp.queries = {Query{"a", a}};
  auto s = makeSampler("auto", 40000);
  s.prepare(gp);
  const double before = s.marginals({}).marginals[0].probability;
  s.setProbabilities({{0, 0.9}});
  const auto r = s.marginals({});
  EXPECT_NEAR(before, 0.1, 0.01);
  EXPECT_NEAR(r.marginals[0].probability, 0.9, 4 * r.marginals[0].standardError);
  EXPECT_THROW(s.setProbabilities({{5, 0.5}}), ModelError);
}
