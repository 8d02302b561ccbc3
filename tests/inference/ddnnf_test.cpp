// The d-DNNF compiler (compiler = ddnnf) against enumeration: weighted model
// counts of random CNFs, marginals and MPE of random ground programs, new
// probabilities and evidence sets; and compiler = auto's race.
#include "ddnnf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "exact_backend.hpp"
#include "oracle.hpp"
#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/logic/engine.hpp"

using semap::ModelError;
using semap::inference::Cnf;
using semap::inference::compileDdnnf;
using semap::inference::Ddnnf;
using semap::inference::DdnnfLimits;
using semap::inference::ExactBackend;
using semap::inference::Scaled;
using semap::logic::EvidenceItem;
using semap::logic::GroundProgram;
using semap::logic::Literal;
using semap::logic::Query;

using semap::testing::dump;

namespace {

ExactBackend makeBackend(const std::string& compiler, int64_t maxNodes = 50000000) {
  ExactBackend b;
  semap::ParamSet ps(b.parameters());
  ps.set("compiler", compiler);
  ps.set("max_nodes", maxNodes);
  b.configure(ps);
  return b;
}

// Σ over assignments satisfying `cnf` of Π weight(literal), by enumeration
double bruteCount(const Cnf& cnf, const std::vector<double>& w, int conditionOn = -1) {
  const uint32_t n = cnf.variables();
  double total = 0;
  for (uint64_t a = 0; a < (uint64_t{1} << n); ++a) {
    auto lit = [&](uint32_t v) { return Cnf::literal(v, ((a >> v) & 1u) == 0); };
    if (conditionOn >= 0 && lit(static_cast<uint32_t>(conditionOn) >> 1) != static_cast<uint32_t>(conditionOn))
      continue;
    bool ok = true;
    for (size_t c = 0; c < cnf.clauses() && ok; ++c) {
      bool sat = false;
      for (const uint32_t* l = cnf.clauseBegin(c); l != cnf.clauseEnd(c); ++l) sat = sat || lit(*l >> 1) == *l;
      ok = sat;
    }
    if (!ok) continue;
    double p = 1;
    for (uint32_t v = 0; v < n; ++v) p *= w[lit(v)];
    total += p;
  }
  return total;
}

}  // namespace

// Random CNFs (every variable named): the circuit's count, each literal's
// count by the downward pass, and the best model, against enumeration.
TEST(Ddnnf, RandomCnfsCountLikeEnumeration) {
  semap::Rng rng = semap::Seeder(20261225).stream("ddnnf-cnf");
  int satisfiable = 0;
  for (int i = 0; i < 300; ++i) {
    const uint32_t n = 1 + static_cast<uint32_t>(rng() % 10);
    Cnf cnf(n);
    const int clauses = static_cast<int>(rng() % (3 * n + 1));
    for (int c = 0; c < clauses; ++c) {
      std::vector<uint32_t> lits;
      const int len = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < len; ++k) lits.push_back(Cnf::literal(static_cast<uint32_t>(rng() % n), rng() % 2 == 0));
      cnf.addClause(lits);
    }
    std::vector<double> w(2 * n);
    for (double& x : w) x = (rng() % 5 == 0) ? 0.0 : (1 + rng() % 1000) / 1000.0;
    std::vector<uint32_t> scope(n);
    for (uint32_t v = 0; v < n; ++v) scope[v] = v;
    const Ddnnf d = compileDdnnf(cnf, scope, std::vector<char>(n, 1), DdnnfLimits{});
    std::vector<Scaled> value, derivative;
    d.evaluate(w, value);
    const double want = bruteCount(cnf, w);
    SCOPED_TRACE("cnf " + std::to_string(i));
    EXPECT_NEAR(value[d.root()].value(), want, 1e-12 * std::max(1.0, want));
    d.differentiate(value, n, derivative);
    for (uint32_t l = 0; l < 2 * n; ++l) {
      const double got = semap::inference::product(Scaled::of(w[l]), derivative[l]).value();
      EXPECT_NEAR(got, bruteCount(cnf, w, static_cast<int>(l)), 1e-12) << "literal " << l;
    }
    std::vector<double> logW(2 * n);
    for (size_t l = 0; l < logW.size(); ++l) logW[l] = std::log(w[l]);
    std::vector<char> model(n, 0);
    const double best = d.maximize(logW, model);
    double bestBrute = 0;
    for (uint64_t a = 0; a < (uint64_t{1} << n); ++a) {
      Cnf one(n);
      std::vector<double> ind(2 * n, 0.0);
      for (uint32_t v = 0; v < n; ++v)
        ind[Cnf::literal(v, ((a >> v) & 1u) == 0)] = w[Cnf::literal(v, ((a >> v) & 1u) == 0)];
      bestBrute = std::max(bestBrute, bruteCount(cnf, ind));
    }
    if (want == 0) {
      EXPECT_TRUE(std::isinf(best) || bestBrute == 0);
      continue;
    }
    ++satisfiable;
    EXPECT_NEAR(std::exp(best), bestBrute, 1e-12);
    // the model found satisfies the CNF and weighs what maximize() says
    std::vector<double> ind(2 * n, 0.0);
    for (uint32_t v = 0; v < n; ++v) ind[Cnf::literal(v, model[v] == 0)] = w[Cnf::literal(v, model[v] == 0)];
    EXPECT_NEAR(bruteCount(cnf, ind), std::exp(best), 1e-12);
  }
  EXPECT_GT(satisfiable, 100);
}

// Hundreds of random ground programs: marginals under the program's evidence
// and under other evidence sets, after new probabilities too, and the MPE,
// against possible-world enumeration.
TEST(Ddnnf, AgreesWithEnumerationOnRandomPrograms) {
  const uint64_t root = 20261225;
  int checked = 0, zeroEvidence = 0, mpes = 0;
  for (uint64_t i = 0; i < 400; ++i) {
    semap::Rng rng = semap::Seeder(root).stream("random-program", i);
    GroundProgram gp = semap::testing::randomProgram(rng, 7, 3, 16);
    SCOPED_TRACE("seed " + std::to_string(root) + " program " + std::to_string(i) + "\n" + dump(gp));
    auto ex = makeBackend("ddnnf");
    ex.prepare(gp);
    EXPECT_STREQ(ex.stats().compiler, "ddnnf");
    for (int round = 0; round < 3; ++round) {
      if (round > 0) {  // new probabilities, groups kept at or below 1
        const auto updates = semap::testing::randomProbabilityUpdates(gp, rng);
        ex.setProbabilities(updates);
        for (const auto& u : updates) gp.facts[static_cast<size_t>(u.fact)].probability = u.probability;
      }
      std::vector<EvidenceItem> other;
      for (int j = 0; j < 2; ++j)
        other.push_back(
            EvidenceItem{semap::logic::positive(1 + static_cast<int>(rng() % (gp.nodes.size() - 1))), rng() % 2 == 0});
      for (const auto* ev : {&gp.evidence, &other}) {
        const auto oracle = semap::testing::enumerateWorlds(gp, *ev);
        if (oracle.evidence == 0) {
          EXPECT_THROW(ex.marginals(*ev, false), ModelError);
          EXPECT_THROW(ex.mostProbableExplanation(*ev, false), ModelError);
          ++zeroEvidence;
          continue;
        }
        const auto r = ex.marginals(*ev, false);
        EXPECT_NEAR(r.evidenceProbability, oracle.evidence, 1e-12);
        for (size_t q = 0; q < gp.queries.size(); ++q)
          EXPECT_NEAR(r.marginals[q].probability, oracle.conditional(q), 1e-9) << "query " << q << " round " << round;
        ++checked;
        const double bestP = semap::testing::bestWorldProbability(gp, *ev);
        const semap::Explanation mpe = ex.mostProbableExplanation(*ev, false);
        EXPECT_NEAR(std::exp(mpe.logProbability), bestP, 1e-12);
        EXPECT_NEAR(semap::logic::worldLogProbability(gp, mpe.facts), mpe.logProbability, 1e-9);
        const auto values = semap::logic::nodeValues(gp, mpe.facts);
        for (const EvidenceItem& e : *ev) EXPECT_EQ(semap::logic::literalHolds(values, e.literal), e.value);
        ++mpes;
      }
    }
  }
  EXPECT_GT(checked, 1500);
  EXPECT_GT(mpes, 1500);
  EXPECT_GT(zeroEvidence, 0);
}

// An annotated disjunction of seven members (the "at most one" ladder) and
// one whose members take all the mass (no "none"), by hand.
TEST(Ddnnf, LargeAnnotatedDisjunctions) {
  GroundProgram gp;
  const int g = gp.addGroup("where");
  std::vector<Literal> at;
  for (int i = 0; i < 7; ++i) at.push_back(gp.addFact("at" + std::to_string(i), 0.1 + 0.01 * i, g));
  const int h = gp.addGroup("coin");
  const Literal heads = gp.addFact("heads", 0.25, h);
  const Literal tails = gp.addFact("tails", 0.75, h);
  const Literal seen = gp.addOr({gp.addAnd({at[2], heads}), gp.addAnd({at[5], tails})}, "seen");
  gp.queries = {Query{"at2", at[2]}, Query{"at5", at[5]}, Query{"none", -gp.addOr(at)}, Query{"tails", tails}};
  gp.evidence = {EvidenceItem{seen, true}};
  auto ex = makeBackend("ddnnf");
  ex.prepare(gp);
  const auto r = ex.marginals({});
  const double a = 0.12 * 0.25, b = 0.15 * 0.75;
  EXPECT_NEAR(r.evidenceProbability, a + b, 1e-15);
  EXPECT_NEAR(r.marginals[0].probability, a / (a + b), 1e-14);
  EXPECT_NEAR(r.marginals[1].probability, b / (a + b), 1e-14);
  EXPECT_NEAR(r.marginals[2].probability, 0.0, 1e-15);
  EXPECT_NEAR(r.marginals[3].probability, b / (a + b), 1e-14);
  const auto plain = ex.marginals({}, false);
  EXPECT_NEAR(plain.marginals[2].probability, 1 - (0.7 + 0.21), 1e-14);
  // evidence ruling out both coin faces is impossible
  EXPECT_THROW(ex.marginals({EvidenceItem{heads, false}, EvidenceItem{tails, false}}), ModelError);
}

// A group's mass left to "none" is rounding only within a few ulps: 4e-13
// of `0.9999999999995::a; 1e-13::b.` is a real outcome, under both compilers
// alike (a 1e-12 tolerance made it 0: the OBDD gave a = 1 and refused
// evidence on b, the d-DNNF rescaled a, audit Q). A sum past 1 is scaled to
// 1 by both.
TEST(Ddnnf, BothCompilersKeepTheSmallMassOfAGroup) {
  for (const std::string compiler : {"obdd", "ddnnf"}) {
    GroundProgram gp;
    const int g = gp.addGroup("ad");
    const Literal a = gp.addFact("a", 0.9999999999995, g);
    const Literal b = gp.addFact("b", 1e-13, g);
    gp.queries = {Query{"a", a}, Query{"b", b}, Query{"neither", gp.addAnd({-a, -b})}, Query{"not_a", -a}};
    auto ex = makeBackend(compiler);
    ex.prepare(gp);
    const auto r = ex.marginals({});
    EXPECT_NEAR(r.marginals[0].probability, 0.9999999999995, 1e-16) << compiler;
    EXPECT_NEAR(r.marginals[1].probability, 1e-13, 1e-20) << compiler;
    // 0.9999999999995 is 1 - 5.0004e-13 as a double: what is left is that, less b
    // (the OBDD carries P and 1 - P apart, exact to the last bit; the d-DNNF's
    // count of a complement is exact to about 1e-16 absolute)
    const double notA = 1 - 0.9999999999995, within = compiler == "obdd" ? 1e-20 : 1e-16;
    EXPECT_NEAR(r.marginals[2].probability, notA - 1e-13, within) << compiler;
    EXPECT_NEAR(r.marginals[3].probability, notA, within) << compiler;
    const auto onB = ex.marginals({EvidenceItem{b, true}});
    EXPECT_NEAR(onB.marginals[0].probability, 0.0, 1e-15) << compiler << ": evidence on b is possible";

    GroundProgram over;
    const int h = over.addGroup("over");
    const Literal z1 = over.addFact("z1", 0.6, h);
    const Literal z2 = over.addFact("z2", 0.4000000001, h);
    over.queries = {Query{"z1", z1}, Query{"z2", z2}};
    auto ox = makeBackend(compiler);
    ox.prepare(over);
    const auto o = ox.marginals({});
    EXPECT_NEAR(o.marginals[0].probability, 0.6 / 1.0000000001, 1e-15) << compiler;
    EXPECT_NEAR(o.marginals[1].probability, 0.4000000001 / 1.0000000001, 1e-15) << compiler;
  }
}

// A 2000-step HMM: the circuit's depth is the search's, P(e) ≈ e^-1300,
// and the answer matches the forward algorithm.
TEST(Ddnnf, LongHmmChainDoesNotUnderflow) {
  const int T = 2000;
  const auto hmm = semap::testing::umbrellaHmm(T, 7);
  auto ex = makeBackend("ddnnf");
  ex.prepare(hmm.program);
  const auto r = ex.marginals({});
  EXPECT_NEAR(r.marginals[0].probability, hmm.sunAtEnd, 1e-9);
  EXPECT_LT(hmm.logEvidence, -800);
  EXPECT_EQ(r.evidenceProbability, 0.0);  // underflows a double; the scaled passes do not
  EXPECT_NEAR(r.logEvidenceProbability, hmm.logEvidence, 1e-9 * -hmm.logEvidence);
  EXPECT_LT(ex.stats().circuitNodes, 60u * T);
}

namespace {
// A noisy-or diagnosis network (QMR-like): `diseases` rare causes, as many
// findings, each with three causes and a leak, every finding observed.
GroundProgram noisyOr(int diseases, uint64_t seed) {
  semap::Rng rng = semap::Seeder(seed).stream("noisy-or");
  GroundProgram gp;
  std::vector<Literal> disease;
  for (int d = 0; d < diseases; ++d)
    disease.push_back(gp.addFact("d" + std::to_string(d), 0.005 + (rng() % 25) / 1000.0));
  for (int f = 0; f < diseases; ++f) {
    std::vector<Literal> causes{gp.addFact("leak", 0.01)};
    for (int k = 0; k < 3; ++k) {
      const Literal c = gp.addFact("c", 0.1 + (rng() % 700) / 1000.0);
      causes.push_back(gp.addAnd({disease[static_cast<size_t>(rng() % static_cast<uint64_t>(diseases))], c}));
    }
    gp.evidence.push_back(EvidenceItem{gp.addOr(causes, "finding"), rng() % 10 < 3});
  }
  for (int d = 0; d < diseases; ++d)
    gp.queries.push_back(Query{"d" + std::to_string(d), disease[static_cast<size_t>(d)]});
  return gp;
}
}  // namespace

// compiler = auto keeps the OBDD where its first round fits, and takes the
// d-DNNF where every order's OBDD fails: a noisy-or network whose OBDD
// passes a node limit that its d-DNNF fits in easily.
TEST(Ddnnf, TheAutoCompilerRacesTheDdnnfWhenTheObddFails) {
  const GroundProgram small = noisyOr(12, 1);
  auto smallAuto = makeBackend("auto");
  smallAuto.prepare(small);
  EXPECT_STREQ(smallAuto.stats().compiler, "obdd");
  auto smallDdnnf = makeBackend("ddnnf");
  smallDdnnf.prepare(small);
  const auto a = smallAuto.marginals({}), b = smallDdnnf.marginals({});
  for (size_t q = 0; q < a.marginals.size(); ++q)
    EXPECT_NEAR(a.marginals[q].probability, b.marginals[q].probability, 1e-12);

  const GroundProgram big = noisyOr(40, 2);
  auto obdd = makeBackend("obdd", 100000);
  EXPECT_THROW(obdd.prepare(big), ModelError);
  auto autoBackend = makeBackend("auto", 100000);
  autoBackend.prepare(big);
  EXPECT_STREQ(autoBackend.stats().compiler, "ddnnf");
  auto ddnnf = makeBackend("ddnnf");
  ddnnf.prepare(big);
  const auto r = autoBackend.marginals({}), s = ddnnf.marginals({});
  ASSERT_EQ(r.marginals.size(), 40u);
  for (size_t q = 0; q < r.marginals.size(); ++q) {
    EXPECT_EQ(r.marginals[q].probability, s.marginals[q].probability);
    EXPECT_GE(r.marginals[q].probability, 0.0);
  }
  // and the d-DNNF's own node limit
  auto tiny = makeBackend("ddnnf", 1000);
  EXPECT_THROW(tiny.prepare(noisyOr(60, 3)), ModelError);
}

// prefer = ddnnf (what `semap prob --lfi` asks for) tries the d-DNNF first
// in each round: an HMM gets it; ProbLog2's grid_7, whose d-DNNF passes the
// first round's budget (476 131 nodes) and whose OBDD does not, keeps the OBDD.
TEST(Ddnnf, PreferDdnnfTriesItFirstAndFallsBackToTheObdd) {
  auto preferring = [] {
    ExactBackend b;
    semap::ParamSet ps(b.parameters());
    ps.set("prefer", std::string("ddnnf"));
    b.configure(ps);
    return b;
  };
  const auto hmm = semap::testing::umbrellaHmm(40, 3);
  auto a = preferring();
  a.prepare(hmm.program);
  EXPECT_STREQ(a.stats().compiler, "ddnnf");
  EXPECT_NEAR(a.marginals({}).marginals[0].probability, hmm.sunAtEnd, 1e-12);
  auto plain = makeBackend("auto");
  plain.prepare(hmm.program);
  EXPECT_STREQ(plain.stats().compiler, "obdd");

  semap::logic::Program program;
  semap::DiagnosticSink sink;
  ASSERT_TRUE(program.loadFile(std::string(SEMAP_SHARED_DIR) + "/problog/bench/grid_7.pl", sink))
      << sink.renderToString();
  const GroundProgram grid = program.ground();
  auto b = preferring();
  b.prepare(grid);
  EXPECT_STREQ(b.stats().compiler, "obdd");
  EXPECT_NEAR(b.marginals({}).marginals[0].probability, 0.7006986797, 1e-9);
}
