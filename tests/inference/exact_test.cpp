// The exact backend against hand-computed answers and the brute-force oracle.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "bdd.hpp"
#include "exact_backend.hpp"
#include "oracle.hpp"
#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/logic/engine.hpp"

using semap::ModelError;
using semap::inference::Bdd;
using semap::inference::ExactBackend;
using semap::logic::EvidenceItem;
using semap::logic::GroundProgram;
using semap::logic::Literal;
using semap::logic::Query;

using semap::testing::dump;

namespace {

ExactBackend makeExact(const std::string& order = "auto") {
  ExactBackend b;
  semap::ParamSet ps(b.parameters());
  ps.set("order", order);
  b.configure(ps);
  return b;
}

}  // namespace

TEST(Bdd, CanonicalAndComplement) {
  Bdd bdd(3, 1000);
  const auto a = bdd.variable(0), b = bdd.variable(1), c = bdd.variable(2);
  const auto f = bdd.disj(bdd.conj(a, b), c);
  const auto g = bdd.disj(bdd.conj(b, a), c);
  EXPECT_EQ(f, g);
  // De Morgan is free: not(a or b) == not a and not b
  EXPECT_EQ(Bdd::negate(bdd.disj(a, b)), bdd.conj(Bdd::negate(a), Bdd::negate(b)));
  EXPECT_EQ(bdd.conj(a, Bdd::negate(a)), Bdd::kFalse);
  EXPECT_EQ(bdd.disj(a, Bdd::negate(a)), Bdd::kTrue);
  std::vector<double> pt{0.5, 0.25, 0.1}, pf{0.5, 0.75, 0.9};
  std::vector<semap::inference::Scaled> pos, neg;
  bdd.evaluate(bdd.sweepOf({f}), pt, pf, pos, neg);
  const double expect = 1 - (1 - 0.5 * 0.25) * (1 - 0.1);
  EXPECT_NEAR(Bdd::valueOf(f, pos, neg).value(), expect, 1e-15);
  EXPECT_NEAR(Bdd::valueOf(Bdd::negate(f), pos, neg).value(), 1 - expect, 1e-15);
}

TEST(Bdd, NodeLimitIsAModelError) {
  Bdd bdd(40, 64);
  std::vector<Bdd::Ref> vars;
  for (uint32_t i = 0; i < 40; ++i) vars.push_back(bdd.variable(i));
  EXPECT_THROW(
      {
        Bdd::Ref f = Bdd::kFalse;
        for (uint32_t i = 0; i < 20; ++i) f = bdd.disj(f, bdd.conj(vars[i], vars[39 - i]));
      },
      ModelError);
}

TEST(Bdd, ScaledDoesNotUnderflow) {
  semap::inference::Scaled x = semap::inference::Scaled::one();
  for (int i = 0; i < 5000; ++i) x = semap::inference::weightedSum(0.5, x, 0.5, semap::inference::Scaled::zero());
  EXPECT_FALSE(x.isZero());
  EXPECT_EQ(x.e, -4999);
  EXPECT_DOUBLE_EQ(semap::inference::ratio(x, x), 1.0);
}

TEST(GroundProgram, BuildsSimplifiesAndValidates) {
  GroundProgram gp;
  EXPECT_EQ(gp.nodes.size(), 1u);
  const Literal a = gp.addFact("a", 0.3);
  const Literal b = gp.addFact("b", 0.6);
  EXPECT_EQ(gp.addAnd({}), GroundProgram::trueLiteral());
  EXPECT_EQ(gp.addOr({}), GroundProgram::falseLiteral());
  EXPECT_EQ(gp.addAnd({a}), a);
  EXPECT_EQ(gp.addAnd({a, -a}), GroundProgram::falseLiteral());
  EXPECT_EQ(gp.addOr({a, -a}), GroundProgram::trueLiteral());
  EXPECT_EQ(gp.addAnd({a, GroundProgram::trueLiteral()}), a);
  const Literal ab = gp.addAnd({a, b, a}, "ab");
  EXPECT_EQ(gp.nodes[static_cast<size_t>(semap::logic::nodeOf(ab))].children.size(), 2u);
  const int g = gp.addGroup("ad");
  gp.addFact("x", 0.5, g);
  gp.addFact("y", 0.5, g);
  EXPECT_EQ(gp.factLiteral(1), b);
  EXPECT_NO_THROW(gp.validate());
  EXPECT_NE(dump(gp).find("and(1, 2) ab"), std::string::npos) << dump(gp);
  EXPECT_THROW(gp.addAnd({99}), ModelError);
  EXPECT_THROW(gp.addFact("z", 1.5), ModelError);
  gp.facts[3].probability = 0.6;  // group now sums to 1.1
  EXPECT_THROW(gp.validate(), ModelError);
}

TEST(Exact, IndependentFactsAndNegation) {
  GroundProgram gp;
  const Literal a = gp.addFact("a", 0.3);
  const Literal b = gp.addFact("b", 0.6);
  const Literal orab = gp.addOr({a, b}, "or");
  const Literal andNot = gp.addAnd({a, -b}, "andnot");
  gp.queries = {Query{"or", orab}, Query{"andnot", andNot}, Query{"false", GroundProgram::falseLiteral()},
                Query{"true", GroundProgram::trueLiteral()}};
  auto ex = makeExact();
  ex.prepare(gp);
  auto r = ex.marginals({});
  ASSERT_EQ(r.marginals.size(), 4u);
  EXPECT_NEAR(r.marginals[0].probability, 1 - 0.7 * 0.4, 1e-15);
  EXPECT_NEAR(r.marginals[1].probability, 0.3 * 0.4, 1e-15);
  EXPECT_EQ(r.marginals[2].probability, 0.0);
  EXPECT_EQ(r.marginals[3].probability, 1.0);
  // evidence b = false
  r = ex.marginals({EvidenceItem{b, false}});
  EXPECT_NEAR(r.evidenceProbability, 0.4, 1e-15);
  EXPECT_NEAR(r.marginals[0].probability, 0.3, 1e-15);
  EXPECT_NEAR(r.marginals[1].probability, 0.3, 1e-15);
}

TEST(Exact, AnnotatedDisjunctionIsMutuallyExclusive) {
  GroundProgram gp;
  const int g = gp.addGroup("0.2::x; 0.5::y");
  const Literal x = gp.addFact("x", 0.2, g);
  const Literal y = gp.addFact("y", 0.5, g);
  gp.queries = {Query{"x", x}, Query{"y", y}, Query{"both", gp.addAnd({x, y})}, Query{"either", gp.addOr({x, y})}};
  auto ex = makeExact();
  ex.prepare(gp);
  auto r = ex.marginals({});
  EXPECT_NEAR(r.marginals[0].probability, 0.2, 1e-15);
  EXPECT_NEAR(r.marginals[1].probability, 0.5, 1e-15);
  EXPECT_NEAR(r.marginals[2].probability, 0.0, 1e-15);
  EXPECT_NEAR(r.marginals[3].probability, 0.7, 1e-15);
  // evidence "not x": y has 0.5 / 0.8
  r = ex.marginals({EvidenceItem{x, false}});
  EXPECT_NEAR(r.marginals[1].probability, 0.5 / 0.8, 1e-15);
  ex.setProbabilities({{0, 0.5}});
  r = ex.marginals({});
  EXPECT_NEAR(r.marginals[3].probability, 1.0, 1e-15);
  EXPECT_THROW(ex.setProbabilities({{0, 0.6}}), ModelError);  // would sum to 1.1
  EXPECT_NEAR(ex.marginals({}).marginals[0].probability, 0.5, 1e-15);  // unchanged by the refused update
}

TEST(Exact, ZeroProbabilityEvidenceIsAModelError) {
  GroundProgram gp;
  const Literal a = gp.addFact("a", 0.0);
  const Literal b = gp.addFact("b", 0.5);
  gp.queries = {Query{"b", b}};
  auto ex = makeExact();
  ex.prepare(gp);
  // the subclass that lets `semap prob` point at the evidence clauses
  EXPECT_THROW(ex.marginals({EvidenceItem{a, true}}), semap::ImpossibleEvidence);
  EXPECT_THROW(ex.marginals({EvidenceItem{b, true}, EvidenceItem{b, false}}), semap::ImpossibleEvidence);
  EXPECT_THROW(ex.marginals({EvidenceItem{GroundProgram::trueLiteral(), false}}), semap::ImpossibleEvidence);
  EXPECT_THROW(ex.mostProbableExplanation({EvidenceItem{a, true}}), semap::ImpossibleEvidence);
  EXPECT_NEAR(ex.marginals({EvidenceItem{a, false}}).marginals[0].probability, 0.5, 1e-15);
}

// An annotated disjunction whose probabilities sum to 1 as decimals leaves no
// "none" outcome, although 1 - 0.7 - 0.3 is 5.6e-17 in floating point: the
// evidence ruling out both heads has probability 0 (it was answered, a: 0.5).
TEST(Exact, ADecimalSumOfOneLeavesNoNoneOutcome) {
  for (const auto& probabilities :
       {std::vector<double>{0.7, 0.3}, std::vector<double>{0.23, 0.41, 0.36}, std::vector<double>{0.43, 0.57}}) {
    GroundProgram gp;
    const int g = gp.addGroup("ad");
    std::vector<EvidenceItem> noneOfThem;
    for (size_t i = 0; i < probabilities.size(); ++i)
      noneOfThem.push_back({gp.addFact("h" + std::to_string(i), probabilities[i], g), false});
    const Literal a = gp.addFact("a", 0.5);
    gp.queries = {Query{"a", a}};
    auto ex = makeExact();
    ex.prepare(gp);
    EXPECT_THROW(ex.marginals(noneOfThem), ModelError) << probabilities.size() << " heads";
    noneOfThem.pop_back();  // the last head alone is left: certain
    EXPECT_NEAR(ex.marginals(noneOfThem).marginals[0].probability, 0.5, 1e-15);
  }
}

TEST(ChainWeights, MembersThatTakeWhatIsLeftAreCertain) {
  const auto w = semap::logic::chainWeights({0.7, 0.3, 1e-17});
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NEAR(w[0].pTrue, 0.7, 1e-15);
  EXPECT_NEAR(w[0].pFalse, 0.3, 1e-15);
  EXPECT_EQ(w[1].pTrue, 1.0) << "0.3 of the 0.30000000000000004 left";
  EXPECT_EQ(w[1].pFalse, 0.0);
  EXPECT_EQ(w[2].pTrue, 0.0) << "nothing is left";
  const auto half = semap::logic::chainWeights({0.2, 0.2}, 0.5);
  EXPECT_NEAR(half[0].pTrue, 0.4, 1e-15);
  EXPECT_NEAR(half[1].pTrue, 0.2 / 0.3, 1e-15);
  EXPECT_NEAR(half[1].pFalse, 0.1 / 0.3, 1e-15);
  // past the mass by more than rounding: scaled to it, as the d-DNNF's count is
  const auto over = semap::logic::chainWeights({0.7, 0.3, 0.2});
  EXPECT_NEAR(over[0].pTrue, 0.7 / 1.2, 1e-15);
  EXPECT_NEAR(over[1].pTrue, (0.3 / 1.2) / (1 - 0.7 / 1.2), 1e-15);
  EXPECT_EQ(over[2].pTrue, 1.0) << "the last takes what is left";
}

TEST(Exact, ProgramEvidenceIsTheDefault) {
  GroundProgram gp;
  const Literal a = gp.addFact("a", 0.5);
  const Literal b = gp.addFact("b", 0.5);
  gp.queries = {Query{"a", a}};
  gp.evidence = {EvidenceItem{gp.addOr({a, b}), true}};
  auto ex = makeExact();
  ex.prepare(gp);
  EXPECT_NEAR(ex.marginals({}).marginals[0].probability, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(ex.marginals({}, false).marginals[0].probability, 0.5, 1e-15);
  EXPECT_NEAR(ex.marginals({EvidenceItem{b, true}}).marginals[0].probability, 0.5, 1e-15);
}

// A two-state HMM over T steps (ProbLog's weather example) against the
// forward algorithm: P(e) is far below the double range at T = 2000.
TEST(Exact, LongHmmChainDoesNotUnderflow) {
  const int T = 2000;
  const auto hmm = semap::testing::umbrellaHmm(T, 7);
  auto ex = makeExact();
  ex.prepare(hmm.program);
  const auto r = ex.marginals({});
  EXPECT_NEAR(r.marginals[0].probability, hmm.sunAtEnd, 1e-9);
  EXPECT_LT(hmm.logEvidence, -800);  // P(e) underflows a double: the scaled evaluation must not
  EXPECT_EQ(r.evidenceProbability, 0.0);
  EXPECT_NEAR(r.logEvidenceProbability, hmm.logEvidence, 1e-9 * -hmm.logEvidence);
  EXPECT_LT(ex.stats().circuitNodes, 40u * T);  // linear in T with the structural order
}

// Hundreds of random programs: the exact backend (each variable order)
// agrees with possible-world enumeration to 1e-9.
TEST(Exact, AgreesWithEnumerationOnRandomPrograms) {
  const uint64_t root = 20261214;
  int checked = 0, zeroEvidence = 0;
  for (uint64_t i = 0; i < 400; ++i) {
    semap::Rng rng = semap::Seeder(root).stream("random-program", i);
    const GroundProgram gp = semap::testing::randomProgram(rng);
    const auto oracle = semap::testing::enumerateWorlds(gp, gp.evidence);
    for (const char* order : {"auto", "topdown", "force", "dfs", "index", "groups"}) {
      SCOPED_TRACE("seed " + std::to_string(root) + " program " + std::to_string(i) + " order " + order + "\n" +
                   dump(gp));
      auto ex = makeExact(order);
      ex.prepare(gp);
      if (oracle.evidence == 0) {
        EXPECT_THROW(ex.marginals({}), ModelError);
        ++zeroEvidence;
        continue;
      }
      const auto r = ex.marginals({});
      EXPECT_NEAR(r.evidenceProbability, oracle.evidence, 1e-12);
      for (size_t q = 0; q < gp.queries.size(); ++q) {
        EXPECT_NEAR(r.marginals[q].probability, oracle.conditional(q), 1e-9) << "query " << q;
        EXPECT_EQ(r.marginals[q].standardError, 0.0);
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 1650);
  EXPECT_GT(zeroEvidence, 0);  // the generator does produce impossible evidence
}

// The most probable explanation against enumeration: same probability (the
// world found is one of the best), a world where the evidence holds, with
// each order, and ModelError exactly when the evidence is impossible.
TEST(Exact, MostProbableExplanationAgreesWithEnumeration) {
  const uint64_t root = 20261222;
  int checked = 0, withGroups = 0;
  for (uint64_t i = 0; i < 400; ++i) {
    semap::Rng rng = semap::Seeder(root).stream("random-program", i);
    const GroundProgram gp = semap::testing::randomProgram(rng, 7, 3, 16);
    const double bestP = semap::testing::bestWorldProbability(gp, gp.evidence);
    for (const char* order : {"topdown", "force", "dfs", "index", "groups"}) {
      SCOPED_TRACE("seed " + std::to_string(root) + " program " + std::to_string(i) + " order " + order + "\n" +
                   dump(gp));
      auto ex = makeExact(order);
      ex.prepare(gp);
      if (bestP == 0) {
        EXPECT_THROW(ex.mostProbableExplanation({}), ModelError);
        continue;
      }
      const semap::Explanation mpe = ex.mostProbableExplanation({});
      EXPECT_NEAR(std::exp(mpe.logProbability), bestP, 1e-12);
      EXPECT_NEAR(semap::logic::worldLogProbability(gp, mpe.facts), mpe.logProbability, 1e-9);
      const auto values = semap::logic::nodeValues(gp, mpe.facts);
      for (const EvidenceItem& e : gp.evidence) EXPECT_EQ(semap::logic::literalHolds(values, e.literal), e.value);
      ++checked;
      if (!gp.groups.empty()) ++withGroups;
    }
  }
  EXPECT_GT(checked, 1400);
  EXPECT_GT(withGroups, 700);
}

// A hand-checked MPE: an AD whose most probable member is ruled out by the
// evidence; the chain variables after the chosen member are not weighed.
TEST(Exact, MostProbableExplanationOfAnAnnotatedDisjunction) {
  GroundProgram gp;
  const int g = gp.addGroup("color");
  const Literal red = gp.addFact("red", 0.5, g);
  const Literal green = gp.addFact("green", 0.3, g);
  const Literal blue = gp.addFact("blue", 0.15, g);  // none: 0.05
  const Literal seen = gp.addFact("seen", 0.9);
  gp.queries.push_back(Query{"q", gp.addOr({green, blue})});
  auto ex = makeExact("index");
  ex.prepare(gp);
  semap::Explanation m = ex.mostProbableExplanation({});
  EXPECT_NEAR(std::exp(m.logProbability), 0.5 * 0.9, 1e-12);
  EXPECT_EQ(m.facts, (std::vector<char>{1, 0, 0, 1}));
  m = ex.mostProbableExplanation({EvidenceItem{red, false}});
  EXPECT_NEAR(std::exp(m.logProbability), 0.3 * 0.9, 1e-12);
  EXPECT_EQ(m.facts, (std::vector<char>{0, 1, 0, 1}));
  m = ex.mostProbableExplanation({EvidenceItem{red, false}, EvidenceItem{green, false}, EvidenceItem{seen, false}});
  EXPECT_NEAR(std::exp(m.logProbability), 0.15 * 0.1, 1e-12);
  EXPECT_EQ(m.facts, (std::vector<char>{0, 0, 1, 0}));
  m = ex.mostProbableExplanation({EvidenceItem{red, false}, EvidenceItem{green, false}, EvidenceItem{blue, false}});
  EXPECT_NEAR(std::exp(m.logProbability), 0.05 * 0.9, 1e-12);
  EXPECT_THROW(ex.mostProbableExplanation({EvidenceItem{red, true}, EvidenceItem{green, true}}), ModelError);
}

// An object's location (an AD over 32 placements) selecting among noisy-or
// detection facts, as the world compiler asks: with the AD below the detection
// facts the BDD passes a million nodes; the race finds the AD-on-top order.
TEST(Exact, TheRaceKeepsALocationADAboveTheFactsItSelects) {
  const int n = 32;
  std::ostringstream text;
  text.precision(17);
  for (int q = 0; q < n; ++q) text << (q ? "; " : "") << 1.0 / n << "::at(p" << q << ")";
  text << ".\n";
  for (int r = 0; r < n; ++r)
    for (int q = 0; q < n; ++q) {
      const double d = std::hypot(q % 10 - r % 10, q / 10 - r / 10);
      if (d <= 3.0) text << 0.9 * std::exp(-0.8 * d) << "::detected(p" << r << ") :- at(p" << q << ").\n";
    }
  for (int r = 0; r < n; ++r) text << "query(detected(p" << r << ")).\n";
  semap::logic::Program program;
  semap::DiagnosticSink sink;
  ASSERT_TRUE(program.loadString(text.str(), sink, "sensor.pl")) << sink.renderToString();
  const GroundProgram gp = program.ground();
  auto ex = makeExact("auto");
  ex.prepare(gp);
  EXPECT_LT(ex.stats().circuitNodes, 5000u);
  auto groups = makeExact("groups");
  groups.prepare(gp);
  const auto a = ex.marginals({}), b = groups.marginals({});
  // detected(p0) by hand: the placements within 3 m of p0, each 1/n likely
  double p0 = 0;
  for (int q = 0; q < n; ++q) {
    const double d = std::hypot(q % 10, q / 10);
    if (d <= 3.0) p0 += 0.9 * std::exp(-0.8 * d) / n;
  }
  EXPECT_NEAR(a.marginals[0].probability, p0, 1e-12);
  for (size_t q = 0; q < a.marginals.size(); ++q)
    EXPECT_NEAR(a.marginals[q].probability, b.marginals[q].probability, 1e-12);
  // topdown's OBDD alone cannot build it within a million nodes
  auto topdown = makeExact("topdown");
  semap::ParamSet ps(topdown.parameters());
  ps.set("order", std::string("topdown"));
  ps.set("compiler", std::string("obdd"));
  ps.set("max_nodes", int64_t{1000000});
  topdown.configure(ps);
  EXPECT_THROW(topdown.prepare(gp), ModelError);
  // while compiler = auto races the d-DNNF against it, which can
  ps.set("compiler", std::string("auto"));
  topdown.configure(ps);
  topdown.prepare(gp);
  EXPECT_STREQ(topdown.stats().compiler, "ddnnf");
  const auto c = topdown.marginals({});
  for (size_t q = 0; q < a.marginals.size(); ++q)
    EXPECT_NEAR(c.marginals[q].probability, a.marginals[q].probability, 1e-12);
}

// Past its node budget the evidence cache keeps the sets it has and computes
// the others each time (compacting what they leave behind): asked for many
// sets over and over, as learning does, every answer equals the oracle's.
TEST(Exact, EvidenceSetsPastTheCacheBudgetAreComputedAgain) {
  const uint64_t root = 91;
  for (uint64_t i = 0; i < 40; ++i) {
    semap::Rng rng = semap::Seeder(root).stream("random-program", i);
    GroundProgram gp = semap::testing::randomProgram(rng);
    if (gp.nodes.size() < 4) continue;
    ExactBackend tight;
    semap::ParamSet ps(tight.parameters());
    ps.set("cache_nodes", int64_t{0});  // budget: twice the program's own circuits
    tight.configure(ps);
    tight.prepare(gp);
    // evidence sets: each node true, then false, asked for three times round
    std::vector<std::vector<EvidenceItem>> sets;
    for (size_t n = 1; n < gp.nodes.size(); ++n)
      for (bool v : {true, false}) sets.push_back({EvidenceItem{static_cast<Literal>(n + 1), v}});
    for (int round = 0; round < 3; ++round)
      for (const auto& ev : sets) {
        const auto want = semap::testing::enumerateWorlds(gp, ev);
        if (want.evidence <= 1e-12) continue;
        const auto got = tight.marginals(ev, false);
        ASSERT_EQ(got.marginals.size(), gp.queries.size());
        for (size_t q = 0; q < gp.queries.size(); ++q)
          EXPECT_NEAR(got.marginals[q].probability, want.conditional(q), 1e-9) << "program " << i << " round " << round;
        EXPECT_NEAR(got.evidenceProbability, want.evidence, 1e-9);
      }
  }
}

// Changing probabilities without re-preparing equals re-preparing (and the oracle).
TEST(Exact, SetProbabilitiesEqualsRepreparing) {
  const uint64_t root = 77;
  for (uint64_t i = 0; i < 150; ++i) {
    semap::Rng rng = semap::Seeder(root).stream("random-program", i);
    GroundProgram gp = semap::testing::randomProgram(rng);
    auto kept = makeExact();
    kept.prepare(gp);
    for (int round = 0; round < 3; ++round) {
      // new probabilities: independent facts anywhere in [0,1], groups rescaled to stay <= 1
      const auto updates = semap::testing::randomProbabilityUpdates(gp, rng);
      kept.setProbabilities(updates);
      for (const auto& u : updates) gp.facts[static_cast<size_t>(u.fact)].probability = u.probability;
      const auto oracle = semap::testing::enumerateWorlds(gp, gp.evidence);
      auto fresh = makeExact();
      fresh.prepare(gp);
      SCOPED_TRACE("seed " + std::to_string(root) + " program " + std::to_string(i) + " round " +
                   std::to_string(round) + "\n" + dump(gp));
      if (oracle.evidence == 0) {
        EXPECT_THROW(kept.marginals({}), ModelError);
        EXPECT_THROW(fresh.marginals({}), ModelError);
        continue;
      }
      const auto a = kept.marginals({});
      const auto b = fresh.marginals({});
      for (size_t q = 0; q < gp.queries.size(); ++q) {
        EXPECT_NEAR(a.marginals[q].probability, b.marginals[q].probability, 1e-12);
        EXPECT_NEAR(a.marginals[q].probability, oracle.conditional(q), 1e-9);
      }
    }
  }
}

// Evidence passed at marginals() time, many different sets (the cache
// evicts and compacts the BDD past 64 sets) still agree with the oracle.
TEST(Exact, ManyEvidenceSetsThroughTheCache) {
  semap::Rng rng = semap::Seeder(5).stream("evidence-sets");
  GroundProgram gp = semap::testing::randomProgram(rng, 7, 2, 24);
  auto ex = makeExact();
  ex.prepare(gp);
  int compared = 0;
  for (int k = 0; k < 300; ++k) {
    std::vector<EvidenceItem> ev;
    const int n = 1 + static_cast<int>(rng() % 3);
    for (int j = 0; j < n; ++j)
      ev.push_back(EvidenceItem{semap::logic::positive(1 + static_cast<int>(rng() % (gp.nodes.size() - 1))), rng() % 2 == 0});
    const auto oracle = semap::testing::enumerateWorlds(gp, ev);
    if (oracle.evidence == 0) {
      EXPECT_THROW(ex.marginals(ev), ModelError);
      continue;
    }
    const auto r = ex.marginals(ev);
    for (size_t q = 0; q < gp.queries.size(); ++q) EXPECT_NEAR(r.marginals[q].probability, oracle.conditional(q), 1e-9);
    ++compared;
  }
  EXPECT_GT(compared, 50);
}
