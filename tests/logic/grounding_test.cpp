// Grounding: the structure of the ground program, relevance, cycles,
// annotated disjunctions, errors, the programmatic API, export, and
// random programs against a possible-world oracle on the source program.

#include <gtest/gtest.h>

#include <random>

#include "corpus_util.hpp"
#include "semap/logic/term.hpp"

namespace semap::logic {
namespace {

Program fromText(const std::string& text) {
  Program p;
  DiagnosticSink sink;
  EXPECT_TRUE(p.loadString(text, sink, "test.pl")) << sink.renderToString();
  return p;
}

double marginal(const GroundProgram& gp, const std::string& name) {
  auto probs = testing::bruteForce(gp);
  for (size_t i = 0; i < gp.queries.size(); ++i)
    if (gp.queries[i].name == name) return probs[i];
  ADD_FAILURE() << "no query " << name;
  return -1;
}

TEST(Grounding, AGroundCallThatSeveralFactsMatchIsOneAnswer) {
  // each `0.5::b.` is its own cause of b; matched fact by fact, the body
  // `b, e` gave one derivation per pair, times the rules (found by fuzzing:
  // 150 copies ran for minutes). Tabled, b and e are one answer each.
  Program small = fromText("0.5::b.\n0.5::e.\n0.5::a :- b, e.\n0.5::b.\n0.5::e.\n0.5::a :- b, e.\nquery(a).\n");
  GroundProgram g = small.ground();
  EXPECT_NEAR(marginal(g, "a"), 0.75 * 0.75 * 0.75, 1e-12);
  // with arguments, and a fact called twice in one body
  Program args = fromText(
      "0.5::b(1).\n0.3::b(1).\nc(X) :- b(X).\n0.2::d(1).\n0.2::d(2).\nf :- d(1), d(1).\n"
      "query(c(1)). query(f).\n");
  GroundProgram ga = args.ground();
  EXPECT_NEAR(marginal(ga, "c(1)"), 1 - 0.5 * 0.7, 1e-12);
  EXPECT_NEAR(marginal(ga, "f"), 0.2, 1e-12);
  std::string text;
  for (int i = 0; i < 40; ++i) text += "0.5::b.\n0.5::e.\n0.5::a :- b, e.\n";
  Program big = fromText(text + "query(a).\n");
  GroundProgram gb = big.ground();
  EXPECT_LT(gb.nodes.size(), 2000u) << "linear in the copies, not cubic";
}

TEST(Grounding, ConjunctionStructure) {
  Program p = fromText("0.3::a. 0.5::b. c :- a, b. query(c).");
  GroundProgram gp = p.ground();
  ASSERT_NO_THROW(gp.validate());
  ASSERT_EQ(gp.facts.size(), 2u);
  ASSERT_EQ(gp.queries.size(), 1u);
  EXPECT_EQ(gp.queries[0].name, "c");
  const GroundNode& n = gp.nodes[static_cast<size_t>(nodeOf(gp.queries[0].literal))];
  EXPECT_EQ(n.kind, GroundNode::Kind::And);
  EXPECT_EQ(n.children.size(), 2u);
  EXPECT_NEAR(marginal(gp, "c"), 0.15, 1e-12);
}

TEST(Grounding, OnlyRelevantFactsAreGround) {
  Program p = fromText("0.3::a. 0.5::b. 0.2::unused. 0.4::e(X) :- between(1, 100, X).\n"
                       "c :- a. d :- b, unused. query(c).");
  GroundProgram gp = p.ground();
  ASSERT_EQ(gp.facts.size(), 1u);
  EXPECT_EQ(gp.facts[0].name, "a");
  EXPECT_EQ(gp.queries[0].literal, gp.factLiteral(0));
}

TEST(Grounding, DeterministicPartsVanish) {
  Program p = fromText("edge(1,2). edge(2,3). path(X,Y) :- edge(X,Y). path(X,Y) :- edge(X,Z), path(Z,Y).\n"
                       "query(path(1,3)). query(path(3,1)).");
  GroundProgram gp = p.ground();
  EXPECT_TRUE(gp.facts.empty());
  ASSERT_EQ(gp.queries.size(), 2u);
  EXPECT_EQ(gp.queries[0].literal, GroundProgram::trueLiteral());
  EXPECT_EQ(gp.queries[1].literal, GroundProgram::falseLiteral());
}

TEST(Grounding, PositiveCyclesKeepLeastModel) {
  Program p = fromText(
      "0.5::e(1,2). 0.5::e(2,1). 0.5::e(2,3). 0.5::e(3,2).\n"
      "edge(X,Y) :- e(X,Y). path(X,Y) :- edge(X,Y). path(X,Y) :- edge(X,Z), path(Z,Y).\n"
      "query(path(1,3)). query(path(1,1)).");
  GroundProgram gp = p.ground();
  ASSERT_NO_THROW(gp.validate());  // acyclic, children before parents
  EXPECT_NEAR(marginal(gp, "path(1,3)"), 0.25, 1e-12);
  EXPECT_NEAR(marginal(gp, "path(1,1)"), 0.25, 1e-12);
  EXPECT_GE(p.stats().cyclicComponents, 1u);
}

TEST(Grounding, AnnotatedDisjunctionIsOneGroup) {
  Program p = fromText("0.3::a; 0.5::b. query(a). query(b). q :- a, b. query(q).");
  GroundProgram gp = p.ground();
  ASSERT_EQ(gp.groups.size(), 1u);
  ASSERT_EQ(gp.facts.size(), 2u);
  EXPECT_EQ(gp.facts[0].group, 0);
  EXPECT_EQ(gp.facts[1].group, 0);
  EXPECT_NEAR(marginal(gp, "q"), 0.0, 1e-12);
  EXPECT_NEAR(marginal(gp, "b"), 0.5, 1e-12);
}

TEST(Grounding, NonGroundQueryGivesOneQueryPerAnswer) {
  Program p = fromText("0.4::p(1). 0.5::p(2). q(X) :- p(X). query(q(X)).");
  GroundProgram gp = p.ground();
  ASSERT_EQ(gp.queries.size(), 2u);
  EXPECT_EQ(gp.queries[0].name, "q(1)");
  EXPECT_EQ(gp.queries[1].name, "q(2)");
}

TEST(Grounding, EvidenceConditions) {
  Program p = fromText("0.7::b. 0.2::e. 0.9::al :- b, e. 0.8::al :- b, \\+e. 0.1::al :- \\+b, e.\n"
                       "evidence(al, true). query(b).");
  GroundProgram gp = p.ground();
  ASSERT_EQ(gp.evidence.size(), 1u);
  EXPECT_NEAR(marginal(gp, "b"), 0.9896551724137932, 1e-9);
}

TEST(Grounding, IntensionalFactsAreOnePerInstance) {
  Program p = fromText("coin(c1). coin(c2). 0.6::heads(C) :- coin(C). some :- heads(_). query(some).");
  GroundProgram gp = p.ground();
  EXPECT_EQ(gp.facts.size(), 2u);
  EXPECT_NEAR(marginal(gp, "some"), 1 - 0.4 * 0.4, 1e-12);
}

TEST(Grounding, ErrorsNameTheirClass) {
  auto kindOf = [](const std::string& text) -> std::string {
    Program p;
    DiagnosticSink sink;
    if (!p.loadString(text, sink, "e.pl")) return "load: " + sink.renderToString();
    try {
      p.ground();
    } catch (const LogicError& e) {
      return e.kind();
    }
    return "none";
  };
  EXPECT_EQ(kindOf("p :- q. query(p)."), "UnknownClause");
  EXPECT_EQ(kindOf(":- unknown(fail). p :- q. query(p)."), "none");
  EXPECT_EQ(kindOf("0.5::a(X). q :- a(_). query(q)."), "NonGroundProbabilisticClause");
  EXPECT_EQ(kindOf("0.5::f. p :- f, \\+p. query(p)."), "NegativeCycle");
  const std::string access = kindOf("X is foo + 1. query(a).");
  EXPECT_NE(access.find("e.pl:1:1: error: cannot overwrite built-in 'is/2' (AccessError)"), std::string::npos) << access;
  Program p;
  DiagnosticSink sink;
  EXPECT_FALSE(p.loadString("0.6::a; 0.7::b.", sink, "ad.pl"));
  EXPECT_NE(sink.renderToString().find("more than 1"), std::string::npos);
}

TEST(Grounding, UnknownClauseNamesTheClause) {
  Program p = fromText("a.\np :- a, missing(1).\nquery(p).");
  try {
    p.ground();
    FAIL();
  } catch (const LogicError& e) {
    EXPECT_EQ(e.kind(), "UnknownClause");
    EXPECT_NE(std::string(e.what()).find("test.pl:2:9"), std::string::npos) << e.what();  // at the call
    EXPECT_NE(std::string(e.what()).find("missing/1"), std::string::npos) << e.what();
  }
}

TEST(Grounding, InfinitelyManyAnswersStopAtTheLimit) {
  // tabling would derive nat(0), nat(s(0)), ... forever
  for (const char* text : {"nat(0).\nnat(s(X)) :- nat(X).\nquery(nat(_)).",
                           "n(0).\nn(X) :- n(Y), X is Y + 1.\nquery(n(_))."}) {
    Program p = fromText(text);
    GroundingOptions options;
    options.maxAnswers = 5000;
    try {
      p.ground(options);
      ADD_FAILURE() << "grounded " << text;
    } catch (const LogicError& e) {
      EXPECT_EQ(e.kind(), "GroundingError");
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("test.pl:2:1: error: grounding derived more than 5000 atoms", 0), 0u) << what;
      EXPECT_LT(what.size(), 600u) << "the last atom is cut short";
    }
  }
  // a finite program under the limit grounds as before
  Program finite = fromText("n(0).\nn(X) :- n(Y), Y < 4000, X is Y + 1.\nq :- n(4000).\nquery(q).");
  GroundingOptions options;
  options.maxAnswers = 5000;
  EXPECT_EQ(finite.ground(options).queries.size(), 1u);
}

TEST(Grounding, DeepTermsAndLongListsDoNotOverflowTheStack) {
  TermStore st;
  const SymbolId s = st.symbol("s");
  TermId t = st.integer(0);
  for (int i = 0; i < 1000000; ++i) t = st.compound(s, &t, 1);
  const std::string shown = st.str(t);
  EXPECT_EQ(shown.rfind("s(s(s(", 0), 0u);
  EXPECT_NE(shown.find("..."), std::string::npos);
  EXPECT_LT(shown.size(), 100000u);
  EXPECT_THROW(st.source(t), InputError);  // source text must be whole or nothing
  // the standard order compares long chains and lists without recursing on their last argument
  TermId u = st.integer(1);
  for (int i = 0; i < 1000000; ++i) u = st.compound(s, &u, 1);
  EXPECT_EQ(st.compare(t, u), -1);
  EXPECT_EQ(st.compare(u, t), 1);
  std::vector<TermId> items(1000000, st.integer(7));
  const TermId l1 = st.list(items);
  items.back() = st.integer(8);
  const TermId l2 = st.list(items);
  EXPECT_EQ(st.compare(l1, l2), -1);
  EXPECT_EQ(st.compare(l2, l1), 1);
  TermId shallow = st.integer(0);
  for (int i = 0; i < 100; ++i) shallow = st.compound(s, &shallow, 1);
  EXPECT_EQ(st.str(shallow).find("..."), std::string::npos);
}

TEST(Grounding, ProgrammaticApiAndExportRoundTrip) {
  Program p;
  p.addFact("at(cup,table)", 0.3);
  p.addFact("at(cup,shelf)", 0.25);
  p.addClause("found(X) :- at(X,P), seen(P).");
  p.addFact("seen(table)", 0.9);
  p.addFact("seen(shelf)", 0.5);
  p.addQuery("found(cup)");
  p.addEvidence("seen(shelf)", false);
  GroundProgram gp = p.ground();
  const double direct = marginal(gp, "found(cup)");
  EXPECT_NEAR(direct, 0.3 * 0.9, 1e-12);
  Program again;
  DiagnosticSink sink;
  ASSERT_TRUE(again.loadString(p.toProblog(), sink, "export.pl")) << sink.renderToString() << p.toProblog();
  EXPECT_NEAR(marginal(again.ground(), "found(cup)"), direct, 1e-12);
  EXPECT_THROW(p.addClause("broken :- ."), InputError);
  EXPECT_THROW(p.addFact("x", 1.5), InputError);
}

// Random propositional programs (positive cycles, negation on facts and on
// lower atoms) against the least model of every world computed directly.
TEST(Grounding, RandomProgramsAgreeWithWorldEnumeration) {
  std::mt19937 rng(20251214);
  for (int trial = 0; trial < 200; ++trial) {
    const int nf = 2 + static_cast<int>(rng() % 5), nd = 2 + static_cast<int>(rng() % 5);
    std::vector<double> pf(static_cast<size_t>(nf));
    std::string text;
    for (int f = 0; f < nf; ++f) {
      pf[static_cast<size_t>(f)] = static_cast<double>(1 + rng() % 9) / 10.0;
      text += formatFloat(pf[static_cast<size_t>(f)]) + "::f" + std::to_string(f) + ".\n";
    }
    struct Rule {
      int head;
      std::vector<int> facts, negFacts, atoms, negAtoms;
    };
    std::vector<Rule> rules;
    for (int r = 0; r < nd * 2; ++r) {
      Rule rule;
      rule.head = static_cast<int>(rng() % static_cast<unsigned>(nd));
      std::string body;
      int len = 1 + static_cast<int>(rng() % 3);
      for (int k = 0; k < len; ++k) {
        int kind = static_cast<int>(rng() % 4);
        if (kind == 0) rule.facts.push_back(static_cast<int>(rng() % static_cast<unsigned>(nf)));
        else if (kind == 1) rule.negFacts.push_back(static_cast<int>(rng() % static_cast<unsigned>(nf)));
        else if (kind == 2) rule.atoms.push_back(static_cast<int>(rng() % static_cast<unsigned>(nd)));
        else if (rule.head > 0) rule.negAtoms.push_back(static_cast<int>(rng() % static_cast<unsigned>(rule.head)));
      }
      // negated atoms must be below every atom they could reach back from: keep
      // them only when no positive path leads back (checked below by stratifying).
      rules.push_back(rule);
    }
    // stratify: negation on d_j only when j < head and d_j does not depend on d_head
    auto dependsOn = [&](int from, int to) {
      std::vector<char> seen(static_cast<size_t>(nd), 0);
      std::vector<int> work = {from};
      while (!work.empty()) {
        int x = work.back();
        work.pop_back();
        if (x == to) return true;
        if (seen[static_cast<size_t>(x)]) continue;
        seen[static_cast<size_t>(x)] = 1;
        for (const Rule& r : rules)
          if (r.head == x) {
            for (int a : r.atoms) work.push_back(a);
            for (int a : r.negAtoms) work.push_back(a);
          }
      }
      return false;
    };
    for (Rule& r : rules) {
      std::vector<int> keep;
      for (int a : r.negAtoms)
        if (!dependsOn(a, r.head)) keep.push_back(a);
      r.negAtoms = keep;
    }
    for (const Rule& r : rules) {
      std::string body;
      auto add = [&](const std::string& s) { body += (body.empty() ? "" : ", ") + s; };
      for (int f : r.facts) add("f" + std::to_string(f));
      for (int f : r.negFacts) add("\\+f" + std::to_string(f));
      for (int a : r.atoms) add("d" + std::to_string(a));
      for (int a : r.negAtoms) add("\\+d" + std::to_string(a));
      if (body.empty()) body = "true";
      text += "d" + std::to_string(r.head) + " :- " + body + ".\n";
    }
    for (int d = 0; d < nd; ++d) text += "query(d" + std::to_string(d) + ").\n";
    text += ":- unknown(fail).\n";

    Program p;
    DiagnosticSink sink;
    ASSERT_TRUE(p.loadString(text, sink, "random.pl")) << sink.renderToString();
    GroundProgram gp;
    try {
      gp = p.ground();
    } catch (const LogicError& e) {
      if (e.kind() == "NegativeCycle") continue;  // the stratification above is conservative enough
      FAIL() << e.what() << "\n" << text;
    }
    ASSERT_NO_THROW(gp.validate()) << text;
    auto probs = testing::bruteForce(gp);
    // oracle: per world, the stratified least model by iteration to a fixpoint
    std::vector<double> oracle(static_cast<size_t>(nd), 0);
    for (uint32_t w = 0; w < (1u << nf); ++w) {
      double weight = 1;
      for (int f = 0; f < nf; ++f) weight *= (w >> f & 1) ? pf[static_cast<size_t>(f)] : 1 - pf[static_cast<size_t>(f)];
      std::vector<char> val(static_cast<size_t>(nd), 0);
      // strata: iterate positive rules to fixpoint, evaluating negated atoms
      // only after their own (lower) atoms are final: repeat whole fixpoints
      for (int outer = 0; outer <= nd; ++outer) {
        std::vector<char> lfp(static_cast<size_t>(nd), 0);
        for (bool changed = true; changed;) {
          changed = false;
          for (const Rule& r : rules) {
            bool ok = true;
            for (int f : r.facts) ok = ok && (w >> f & 1);
            for (int f : r.negFacts) ok = ok && !(w >> f & 1);
            for (int a : r.atoms) ok = ok && lfp[static_cast<size_t>(a)];
            for (int a : r.negAtoms) ok = ok && !val[static_cast<size_t>(a)];
            if (ok && !lfp[static_cast<size_t>(r.head)]) lfp[static_cast<size_t>(r.head)] = changed = true;
          }
        }
        val = lfp;
      }
      for (int d = 0; d < nd; ++d)
        if (val[static_cast<size_t>(d)]) oracle[static_cast<size_t>(d)] += weight;
    }
    for (int d = 0; d < nd; ++d) {
      std::string name = "d" + std::to_string(d);
      double got = 0;
      for (size_t q = 0; q < gp.queries.size(); ++q)
        if (gp.queries[q].name == name) got = probs[q];
      ASSERT_NEAR(got, oracle[static_cast<size_t>(d)], 1e-9) << "trial " << trial << " " << name << "\n" << text;
    }
  }
}

}  // namespace
}  // namespace semap::logic

namespace semap::logic {
namespace {

// the message of grounding `text` as g.pl, without its "Kind: " prefix
std::string groundingErrorOf(const std::string& text) {
  const std::string e = testing::groundingError(text, "g.pl");
  const size_t colon = e.find(": ");
  const bool kind = colon != std::string::npos && e.substr(0, colon).find(':') == std::string::npos;
  return kind ? e.substr(colon + 2) : e;
}

// Errors point at the goal that raised them (audit K: column 1 of the
// clause, or a line of the built-in library, before), a library's at the
// user's call into it.
TEST(Grounding, ErrorsNameTheGoalThatRaisedThem) {
  const std::vector<std::pair<const char*, const char*>> cases = {
      {"b :- true,\n  X is foo + 1, X > 0.\nquery(b).", "g.pl:2:3: error: 'foo' is not an arithmetic function"},
      {"p :- findall(X, undefined_thing(X), L), length(L, 1).\nquery(p).",
       "g.pl:1:17: error: unknown predicate 'undefined_thing/1'"},
      {"n(C) :- member(X, [1]),\n    exclude(gt1, [1,2], C).\nquery(n(_)).",
       "g.pl:2:5: error: unknown predicate 'gt1/1' (inside the library's exclude/3)"},
      // the goal as called is matched against the goals as written
      {"q(1). q(2).\np :- q(X), r(X, a), r(X, b).\nr(_, a).\nr(2, b) :- missing.\nquery(p).",
       "g.pl:4:12: error: unknown predicate 'missing/0'"},
      {"p :- q(1), s(2).\nq(_).\nquery(p).", "g.pl:1:12: error: unknown predicate 's/1'"},
      // a written goal more general than the one called is not it (audit L)
      {"q :- X = 1, Y is X + 1, Z is W + 1.\nquery(q).", "g.pl:1:25: error: arithmetic on an unbound variable"},
      // call/N makes a goal nobody wrote: the call is named, not its argument
      {"q(R) :- X = 1, call(undefined_pred, X, R).\nquery(q(_)).",
       "g.pl:1:16: error: unknown predicate 'undefined_pred/2'"},
      // the goals inside \+ and findall/3 are goals
      {"q :- \\+ missing(1).\nquery(q).", "g.pl:1:9: error: unknown predicate 'missing/1'"},
      {"q :- findall(X, (member(X, [1]), bad(X)), L).\nquery(q).", "g.pl:1:34: error: unknown predicate 'bad/1'"},
      // an unreadable term_string/2 text is a SyntaxError at the call
      {"r(T) :- term_string(T, \"f(\").\nquery(r(_)).",
       "g.pl:1:9: error: cannot read 'f(' as a term: unmatched character '('"},
  };
  for (const auto& [program, expected] : cases) {
    const std::string e = groundingErrorOf(program);
    EXPECT_EQ(e.rfind(expected, 0), 0u) << program << "\n" << e;
  }
}

}  // namespace
}  // namespace semap::logic
