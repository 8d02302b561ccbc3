// The sampling backend against the brute-force oracle: within 4 standard errors.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>

#include "exact_backend.hpp"
#include "oracle.hpp"
#include "sampling_backend.hpp"
#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "sensor_evidence.hpp"

using semap::ModelError;
using semap::PrecisionError;
using semap::inference::SamplingBackend;
using semap::logic::EvidenceItem;
using semap::logic::GroundProgram;
using semap::logic::Literal;
using semap::logic::Query;

using semap::testing::dump;

namespace {

SamplingBackend makeSampler(const std::string& method, int64_t samples) {
  SamplingBackend b;
  semap::ParamSet ps(b.parameters());
  ps.set("method", method);
  ps.set("samples", samples);
  b.configure(ps);
  return b;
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
  for (const char* method : {"likelihood", "rejection", "weighting"}) {
    auto s = makeSampler(method, 2000);
    s.prepare(gp);
    EXPECT_THROW(s.marginals({EvidenceItem{a, true}}), ModelError) << method;
    EXPECT_THROW(s.marginals({EvidenceItem{aOrB, true}, EvidenceItem{b, false}}), ModelError) << method;
    EXPECT_THROW(s.marginals({EvidenceItem{x, true}, EvidenceItem{y, true}}), ModelError) << method;
    EXPECT_THROW(s.marginals({EvidenceItem{x, false}, EvidenceItem{y, false}}), ModelError) << method;
    EXPECT_NO_THROW(s.marginals({EvidenceItem{x, false}})) << method;
  }
  // 0.7 + 0.3 leaves no "none" outcome (1 - 0.7 - 0.3 is 5.6e-17 in floating point)
  GroundProgram ad;
  const int h = ad.addGroup("0.7::h0; 0.3::h1");
  const Literal h0 = ad.addFact("h0", 0.7, h);
  const Literal h1 = ad.addFact("h1", 0.3, h);
  ad.queries = {Query{"c", ad.addFact("c", 0.5)}};
  for (const char* method : {"likelihood", "rejection", "weighting"}) {
    auto s = makeSampler(method, 2000);
    s.prepare(ad);
    EXPECT_THROW(s.marginals({EvidenceItem{h0, false}, EvidenceItem{h1, false}}), ModelError) << method;
    EXPECT_NEAR(s.marginals({EvidenceItem{h0, false}}).marginals[0].probability, 0.5, 0.1) << method;
  }
}

// Random programs: sampling (every method) lies within 4 standard errors of
// the enumerated answer whenever the evidence is not too unlikely.
TEST(Sampling, AgreesWithEnumerationOnRandomPrograms) {
  const uint64_t root = 424242;
  int compared = 0;
  for (uint64_t i = 0; i < 120; ++i) {
    semap::Rng rng = semap::Seeder(root).stream("random-program", i);
    const GroundProgram gp = semap::testing::randomProgram(rng);
    const auto oracle = semap::testing::enumerateWorlds(gp, gp.evidence);
    for (const char* method : {"likelihood", "rejection", "weighting"}) {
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

// ---- weighting: evidence on derived atoms, integrated out exactly ----

namespace {

semap::InferenceResult exactAnswer(const GroundProgram& gp) {
  semap::inference::ExactBackend exact;
  exact.prepare(gp);
  return exact.marginals({});
}

}  // namespace

// What the coordinator's global update asks after a 12-look episode: 36
// camera answers, each on a noisy-or detected(O,R,T). Rejection finds no
// world among 20000 that gives every answer; weighting agrees with the exact
// backend within its standard errors, with a large effective sample size.
TEST(Sampling, WeightingAgreesWithExactOnManyNoisyObservations) {
  int compared = 0;
  for (uint64_t seed = 1; seed <= 2; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const GroundProgram gp = semap::testing::sensorEvidenceProgram(36, seed);
    ASSERT_EQ(gp.evidence.size(), 36u);
    ASSERT_EQ(gp.queries.size(), 24u);
    const auto exact = exactAnswer(gp);
    auto s = makeSampler("auto", 20000);
    s.setSeed(seed);
    s.prepare(gp);
    const auto r = s.marginals({});
    EXPECT_GT(r.samples, 100u) << "effective sample size";
    EXPECT_LE(r.samples, 20000u);
    EXPECT_NEAR(std::log(r.evidenceProbability), std::log(exact.evidenceProbability), 0.5);
    for (size_t q = 0; q < gp.queries.size(); ++q) {
      EXPECT_LE(std::fabs(r.marginals[q].probability - exact.marginals[q].probability),
                4 * r.marginals[q].standardError + 1e-9)
          << gp.queries[q].name << " exact " << exact.marginals[q].probability << " sampled "
          << r.marginals[q].probability << " se " << r.marginals[q].standardError;
      EXPECT_GT(r.marginals[q].standardError, 0.0);
      ++compared;
    }
    auto rej = makeSampler("rejection", 20000);
    rej.setSeed(seed);
    rej.prepare(gp);
    EXPECT_THROW(rej.marginals({}), ModelError) << "rejection accepts (almost) no world";
  }
  EXPECT_EQ(compared, 2 * 24);
}

// Over many seeds the weighted estimate's error is as its standard error
// says: about 95% of the answers within 2 SE (a calibration check, not only
// a bound).
TEST(Sampling, WeightingStandardErrorsAreCalibrated) {
  const GroundProgram gp = semap::testing::sensorEvidenceProgram(12, 7);
  const auto exact = exactAnswer(gp);
  int within = 0, total = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    auto s = makeSampler("weighting", 4000);
    s.setSeed(seed);
    s.prepare(gp);
    const auto r = s.marginals({});
    for (size_t q = 0; q < gp.queries.size(); ++q) {
      if (exact.marginals[q].probability < 0.02) continue;
      within += std::fabs(r.marginals[q].probability - exact.marginals[q].probability) <= 2 * r.marginals[q].standardError;
      ++total;
    }
  }
  ASSERT_GT(total, 200);
  const double rate = static_cast<double>(within) / total;
  EXPECT_GT(rate, 0.88) << within << " of " << total;
  EXPECT_LT(rate, 0.995) << "standard errors far too large";
}

// A nested read-once part (an Or under an And, a negated private fact) is
// integrated exactly; a private fact reached along two paths is not read-once
// and is left to rejection; both agree with enumeration.
TEST(Sampling, WeightingIntegratesReadOnceFormulasAndRejectsTheRest) {
  GroundProgram gp;
  const int g = gp.addGroup("loc");
  const Literal x = gp.addFact("x", 0.3, g);
  const Literal y = gp.addFact("y", 0.5, g);
  const Literal u = gp.addFact("u", 0.4);
  const Literal f1 = gp.addFact("f1", 0.2), f2 = gp.addFact("f2", 0.7), f3 = gp.addFact("f3", 0.05);
  // e1 = (x and (f1 or not f2)) or (y and f3) or f4: read-once in the private f's
  const Literal f4 = gp.addFact("f4", 0.01);
  const Literal e1 = gp.addOr({gp.addAnd({x, gp.addOr({f1, -f2})}), gp.addAnd({y, f3}), f4}, "e1");
  // e2 = (u and h) or (y and h): h twice, not read-once
  const Literal h = gp.addFact("h", 0.6);
  const Literal e2 = gp.addOr({gp.addAnd({u, h}), gp.addAnd({y, h})}, "e2");
  gp.queries = {Query{"x", x}, Query{"y", y}, Query{"u", u}};
  for (const auto& ev : std::vector<std::vector<EvidenceItem>>{
           {{e1, true}}, {{e1, false}}, {{e1, true}, {e2, true}}, {{e2, false}, {e1, true}}}) {
    const auto oracle = semap::testing::enumerateWorlds(gp, ev);
    auto s = makeSampler("weighting", 40000);
    s.setSeed(5);
    s.prepare(gp);
    const auto r = s.marginals(ev);
    EXPECT_NEAR(r.evidenceProbability, oracle.evidence, 0.03 * oracle.evidence + 0.002);
    for (size_t q = 0; q < gp.queries.size(); ++q)
      EXPECT_LE(std::fabs(r.marginals[q].probability - oracle.conditional(q)), 4 * r.marginals[q].standardError)
          << gp.queries[q].name << " exact " << oracle.conditional(q) << " sampled " << r.marginals[q].probability;
  }
  // e1 alone: every world counts (the weights vary, none is 0); P(x | e1) is
  // computed with far less noise than rejection's
  auto lw = makeSampler("weighting", 40000);
  lw.prepare(gp);
  auto rej = makeSampler("rejection", 40000);
  rej.prepare(gp);
  const auto a = lw.marginals({{e1, true}}), b = rej.marginals({{e1, true}});
  EXPECT_LT(a.marginals[0].standardError, 0.8 * b.marginals[0].standardError);
  EXPECT_GT(a.samples, b.samples);
}

// Independent parts of a program are weighted apart: evidence on one object
// leaves the other's answers at the full sample size.
TEST(Sampling, WeightingKeepsIndependentComponentsApart) {
  GroundProgram gp;
  const int ga = gp.addGroup("a"), gb = gp.addGroup("b");
  const Literal a1 = gp.addFact("a1", 0.5, ga), a2 = gp.addFact("a2", 0.5, ga);
  const Literal b1 = gp.addFact("b1", 0.3, gb);
  gp.addFact("b2", 0.7, gb);
  // twenty answers "a not seen at 1" (each a noisy-or of a1 and a false positive)
  std::vector<EvidenceItem> ev;
  for (int t = 0; t < 20; ++t) {
    const Literal seen = gp.addOr({gp.addAnd({a1, gp.addFact("d" + std::to_string(t), 0.6)}),
                                   gp.addFact("fp" + std::to_string(t), 0.05)});
    ev.push_back({seen, false});
  }
  gp.queries = {Query{"a1", a1}, Query{"a2", a2}, Query{"b1", b1}};
  const auto oracleA = 0.5 * std::pow(0.4, 20) / (0.5 * std::pow(0.4, 20) + 0.5);  // P(a1 | e)
  auto s = makeSampler("auto", 20000);
  s.prepare(gp);
  const auto r = s.marginals(ev);
  EXPECT_LE(std::fabs(r.marginals[0].probability - oracleA), 4 * r.marginals[0].standardError + 1e-12);
  EXPECT_NEAR(r.marginals[1].probability, 1 - oracleA, 4 * r.marginals[1].standardError + 1e-12);
  EXPECT_NEAR(r.marginals[2].probability, 0.3, 4 * r.marginals[2].standardError);
  EXPECT_NEAR(r.marginals[2].standardError, std::sqrt(0.3 * 0.7 / 20000), 2e-4) << "b sees every world";
  EXPECT_NEAR(r.evidenceProbability, 0.5 * std::pow(0.95, 20) * (1 + std::pow(0.4, 20)), 0.02);
}

// The effective-sample-size floor, once the sample may grow no more, refuses
// with a PrecisionError naming the evidence, the growth tried and what to do;
// evidence of probability 0 under weighting is a plain ModelError.
TEST(Sampling, WeightingRefusesBelowTheEffectiveSampleSizeFloor) {
  const GroundProgram gp = semap::testing::sensorEvidenceProgram(6, 3);
  SamplingBackend s;
  semap::ParamSet ps(s.parameters());
  ps.set("samples", int64_t{2000});
  ps.set("min_ess", 1e6);
  s.configure(ps);
  s.prepare(gp);
  try {
    s.marginals({});
    FAIL() << "an effective sample size below min_ess was accepted";
  } catch (const PrecisionError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("effective sample size"), std::string::npos) << what;
    EXPECT_NE(what.find("evidence(detected(o"), std::string::npos) << what;
    EXPECT_NE(what.find("raise samples"), std::string::npos) << what;
    EXPECT_NE(what.find("of 32000 worlds"), std::string::npos) << "grown 2000 -> 8000 -> 32000: " << what;
    EXPECT_NE(what.find("max_growth = 16"), std::string::npos) << what;
  }
  // detected = true where the object cannot be and no false positive exists
  GroundProgram zero;
  const int g = zero.addGroup("loc");
  const Literal at1 = zero.addFact("at1", 1.0, g);
  const Literal at2 = zero.addFact("at2", 0.0, g);
  const Literal seen = zero.addOr({zero.addAnd({at2, zero.addFact("d", 0.9)})}, "seen");
  zero.queries = {Query{"at1", at1}};
  auto w = makeSampler("weighting", 2000);
  w.prepare(zero);
  EXPECT_THROW(w.marginals({{seen, true}}), ModelError);
}

// Below min_ess the sampler draws again with 4x the worlds (up to samples x
// max_growth) instead of refusing: the answer then comes from the larger
// sample, the same as asking for it directly (the first blocks' streams are
// shared), and max_growth = 1 refuses at once.
TEST(Sampling, TooFewEffectiveSamplesGrowTheSampleBeforeRefusing) {
  const GroundProgram gp = semap::testing::sensorEvidenceProgram(6, 3);
  auto configured = [&](int64_t samples, double minEss, int64_t growth) {
    auto s = std::make_unique<SamplingBackend>();
    semap::ParamSet ps(s->parameters());
    ps.set("samples", samples);
    ps.set("min_ess", minEss);
    ps.set("max_growth", growth);
    s->configure(ps);
    s->setSeed(7);
    s->prepare(gp);
    return s;
  };
  const auto direct = configured(8000, 1, 1)->marginals({});
  const double ess = static_cast<double>(direct.samples);
  ASSERT_GT(ess, 100) << "the program's evidence leaves room to grow";
  // a floor that 2000 worlds miss and 8000 reach
  const double floor = ess / 2;
  EXPECT_THROW(configured(2000, floor, 1)->marginals({}), PrecisionError);
  const auto grown = configured(2000, floor, 16)->marginals({});
  ASSERT_EQ(grown.marginals.size(), direct.marginals.size());
  EXPECT_EQ(grown.samples, direct.samples);
  for (size_t q = 0; q < direct.marginals.size(); ++q) {
    EXPECT_EQ(grown.marginals[q].probability, direct.marginals[q].probability) << direct.marginals[q].query;
  }
}

TEST(Sampling, WeightingIsDeterministicAndSerialEqualsParallel) {
  const GroundProgram gp = semap::testing::sensorEvidenceProgram(12, 2);
  auto run = [&](int threads) {
    semap::parallel::setThreads(threads);
    auto s = makeSampler("weighting", 30000);
    s.setSeed(4);
    s.prepare(gp);
    auto r = s.marginals({});
    semap::parallel::setThreads(0);
    return r;
  };
  const auto a = run(1), b = run(2);
  ASSERT_EQ(a.marginals.size(), b.marginals.size());
  for (size_t q = 0; q < a.marginals.size(); ++q) {
    EXPECT_EQ(a.marginals[q].probability, b.marginals[q].probability);
    EXPECT_EQ(a.marginals[q].standardError, b.marginals[q].standardError);
  }
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.evidenceProbability, b.evidenceProbability);
}

// Evidence far below the double range (audit Q): 1100 clamped facts of 1/2
// are 2^-1100, and 800 observed noisy-ors of 0.36 each e^-817, per world. The
// sampler carries both as logarithms: the answers are those of the evidence,
// ln P(e) is finite and P(e) itself reads 0 (until 2026-12-25 the clamped
// product was a plain double and the evidence was refused as impossible).
TEST(Sampling, EvidenceBelowTheDoubleRangeIsCarriedAsALogarithm) {
  for (const char* method : {"auto", "likelihood"}) {  // rejection never meets 1100 facts
    SCOPED_TRACE(method);
    GroundProgram gp;
    std::vector<EvidenceItem> ev;
    for (int i = 0; i < 1100; ++i) ev.push_back({gp.addFact("f" + std::to_string(i), 0.5), true});
    const Literal g = gp.addFact("g", 0.3);
    gp.queries = {Query{"g", g}, Query{"f0", ev[0].literal}};
    auto s = makeSampler(method, 20000);
    s.prepare(gp);
    const auto r = s.marginals(ev);
    EXPECT_NEAR(r.marginals[0].probability, 0.3, 4 * r.marginals[0].standardError);
    EXPECT_EQ(r.marginals[1].probability, 1.0);
    EXPECT_NEAR(r.logEvidenceProbability, 1100 * std::log(0.5), 1e-9);
    EXPECT_EQ(r.evidenceProbability, 0.0);
  }
  GroundProgram gp;
  const Literal g = gp.addFact("g", 0.3);
  std::vector<EvidenceItem> ev;
  for (int i = 0; i < 800; ++i)
    ev.push_back(
        {gp.addOr({gp.addFact("c" + std::to_string(i), 0.2), gp.addFact("d" + std::to_string(i), 0.2)}), true});
  gp.queries = {Query{"g", g}};
  auto s = makeSampler("weighting", 20000);
  s.prepare(gp);
  const auto r = s.marginals(ev);
  EXPECT_NEAR(r.marginals[0].probability, 0.3, 4 * r.marginals[0].standardError);
  EXPECT_NEAR(r.logEvidenceProbability, 800 * std::log(0.36), 1e-6);
  EXPECT_EQ(r.evidenceProbability, 0.0);
}
