// Learning from interpretations (semap::logic::learnParameters, ProbLog2's
// lfi): closed-form maximum-likelihood values on fully observed data, and
// expectation maximisation with hidden atoms checked iteration for
// iteration against EM by enumerating every possible world.

#include "semap/logic/learning.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "exact_backend.hpp"
#include "oracle.hpp"
#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/logic/engine.hpp"
#include "semap/logic/reader.hpp"
#include "semap/logic/term.hpp"

namespace {

using semap::DiagnosticSink;
using semap::inference::ExactBackend;
using semap::logic::Example;
using semap::logic::GroundProgram;
using semap::logic::LearningOptions;
using semap::logic::LearningResult;
using semap::logic::Literal;
using semap::logic::Program;
using ::testing::HasSubstr;

ExactBackend exactBackend() {
  ExactBackend b;
  semap::ParamSet ps(b.parameters());
  b.configure(ps);
  return b;
}

std::vector<Example> examplesOf(const std::string& text) {
  DiagnosticSink sink;
  auto examples = semap::logic::readExamplesText(text, sink, "examples.pl");
  EXPECT_FALSE(sink.hasErrors()) << sink.renderToString();
  return examples;
}

struct Learned {
  LearningResult result;
  std::vector<Program::Parameter> parameters;
  double value(const std::string& annotation) const {
    for (size_t i = 0; i < parameters.size(); ++i)
      if (parameters[i].annotation == annotation) return result.values[i];
    ADD_FAILURE() << "no parameter " << annotation;
    return -1;
  }
};

Learned learn(const std::string& model, const std::string& examples, const LearningOptions& options = {}) {
  Program program;
  DiagnosticSink sink;
  EXPECT_TRUE(program.loadString(model, sink, "model.pl")) << sink.renderToString();
  ExactBackend backend = exactBackend();
  Learned out;
  out.result = semap::logic::learnParameters(program, examplesOf(examples), backend, options);
  out.parameters = program.learnableParameters();
  return out;
}

// ---- closed forms: every learnable fact observed ---------------------------

TEST(Lfi, ObservedFactsLearnTheirFrequencySharedOverGroundings) {
  const Learned l = learn("t(_)::heads(C) :- coin(C).\ncoin(c1). coin(c2). coin(c3).\n",
                          "evidence(heads(c1), true). evidence(heads(c2), false).\n---\n"
                          "evidence(heads(c1)). evidence(heads(c3)).\n---\nevidence(\\+heads(c2)).\n");
  ASSERT_EQ(l.parameters.size(), 1u);
  EXPECT_EQ(l.parameters[0].annotation, "t(_)::heads(C)");
  EXPECT_NEAR(l.result.values[0], 3.0 / 5.0, 1e-12);  // 3 heads in 5 tosses
  EXPECT_TRUE(l.result.converged);
  EXPECT_EQ(l.result.examples, 3u);
  EXPECT_EQ(l.result.facts, 3u);
  // ln(0.6^3 * 0.4^2)
  EXPECT_NEAR(l.result.logLikelihood, 3 * std::log(0.6) + 2 * std::log(0.4), 1e-9);
}

// An example whose probability is below the double range (1 200 tosses in
// one example: e^-815): the log-likelihood is the closed form's, not -inf
// (until 2026-12-25 it was ln of P(example) as a double, and EM stopped at
// its first iteration).
TEST(Lfi, AnExampleBelowTheDoubleRangeKeepsItsLogLikelihood) {
  std::string examples;
  for (int c = 1; c <= 1200; ++c)
    examples += "evidence(heads(" + std::to_string(c) + "), " + (c <= 700 ? "true" : "false") + ").\n";
  LearningOptions start;
  start.seed = 3;
  const Learned l = learn("t(_)::heads(C) :- between(1, 1200, C).\n", examples, start);
  ASSERT_EQ(l.parameters.size(), 1u);
  EXPECT_NEAR(l.result.values[0], 7.0 / 12.0, 1e-9);
  EXPECT_NEAR(l.result.logLikelihood, 700 * std::log(7.0 / 12) + 500 * std::log(5.0 / 12), 1e-6);
  EXPECT_LT(l.result.logLikelihood, -745) << "P(example) must be below the double range for this test";
  EXPECT_TRUE(l.result.converged);
}

TEST(Lfi, AnnotatedDisjunctionLearnsItsHeadsAndItsNone) {
  const Learned l = learn("t(_)::d(1); t(_)::d(2); t(_)::d(3).\n",
                          "evidence(d(1)).\n---\nevidence(d(1)).\n---\nevidence(d(2)).\n---\n"
                          "evidence(d(1), false). evidence(d(2), false). evidence(d(3), false).\n");
  EXPECT_NEAR(l.value("t(_)::d(1)"), 0.5, 1e-9);
  EXPECT_NEAR(l.value("t(_)::d(2)"), 0.25, 1e-9);
  EXPECT_NEAR(l.value("t(_)::d(3)"), 0.0, 1e-9);  // never seen; the last quarter is "none"
}

// a constant head keeps its probability; the learnable one and "none" share
// the rest in proportion to their counts: 0.5 * 1 / (1 + 3)
TEST(Lfi, ConstantHeadsKeepTheirMass) {
  const Learned l = learn("0.5::a; t(0.2)::b.\n",
                          "evidence(b).\n---\nevidence(a).\n---\nevidence(a).\n---\n"
                          "evidence(a, false). evidence(b, false).\n---\nevidence(a, false). evidence(b, false).\n---\n"
                          "evidence(a, false). evidence(b, false).\n");
  EXPECT_NEAR(l.value("t(0.2)::b"), 0.125, 1e-9);
  EXPECT_DOUBLE_EQ(l.result.initial[0], 0.2);
}

// ProbLog2's own example (its docs' burglary/alarm): burglary is seen in one
// example of three; p_alarm2 explains the only alarm; p_alarm3 can only be
// false; p_alarm1 is never informed and keeps its start.
TEST(Lfi, ProbLogsAlarmExample) {
  const Learned l = learn(
      "t(0.5)::burglary.\n0.2::earthquake.\nt(_)::p_alarm1.\nt(_)::p_alarm2.\nt(_)::p_alarm3.\n"
      "alarm :- burglary, earthquake, p_alarm1.\nalarm :- burglary, \\+earthquake, p_alarm2.\n"
      "alarm :- \\+burglary, earthquake, p_alarm3.\n",
      "evidence(burglary,false).\nevidence(alarm,false).\n-----\nevidence(earthquake,false).\n"
      "evidence(alarm,true).\nevidence(burglary,true).\n-----\nevidence(burglary,false).\n");
  EXPECT_NEAR(l.value("t(0.5)::burglary"), 1.0 / 3.0, 1e-9);
  EXPECT_NEAR(l.value("t(_)::p_alarm2"), 1.0, 1e-9);
  EXPECT_LT(l.value("t(_)::p_alarm3"), 1e-6);
  EXPECT_DOUBLE_EQ(l.value("t(_)::p_alarm1"), l.result.initial[1]);
  EXPECT_TRUE(l.result.converged);
  EXPECT_EQ(l.parameters[0].location.line, 1);
  EXPECT_EQ(l.parameters[3].location.line, 5);
}

TEST(Lfi, RandomStartsFollowTheSeedAndStayInsideTheDisjunction) {
  const std::string model = "t(_)::a; t(_)::b; 0.3::c.\nt(_)::x.\n";
  const std::string examples = "evidence(a).\n---\nevidence(x).\n";
  LearningOptions one, two;
  one.seed = 1;
  two.seed = 2;
  const Learned l1 = learn(model, examples, one), l1again = learn(model, examples, one),
                l2 = learn(model, examples, two);
  EXPECT_EQ(l1.result.initial, l1again.result.initial);
  EXPECT_NE(l1.result.initial, l2.result.initial);
  EXPECT_GT(l1.result.initial[0], 0);
  EXPECT_GT(l1.result.initial[1], 0);
  EXPECT_LT(l1.result.initial[0] + l1.result.initial[1], 0.7);
}

// ---- EM with hidden atoms, against enumeration ------------------------------

// The same EM as learnParameters, by enumerating every world of the program
// grounded with `extraQueries` too (so every head of every learnable clause
// that matters is in it, and no head's share has to be inferred): the
// examples' likelihood and, for each example, the expected count of each
// outcome (each head and "none") of each clause grounding its evidence
// reaches.
struct EnumerationEm {
  GroundProgram gp;
  std::vector<Program::Parameter> params;
  std::vector<Program::LearnableClause> clauses;
  std::vector<Program::FactOrigin> origins;
  std::vector<std::vector<semap::logic::EvidenceItem>> evidence;
  std::vector<std::vector<int>> reached;  // per example: the fact indices its evidence reaches

  EnumerationEm(const std::string& model, const std::vector<Example>& examples, const std::string& extraQueries) {
    Program program;
    DiagnosticSink sink;
    EXPECT_TRUE(program.loadString(model + extraQueries, sink, "oracle.pl")) << sink.renderToString();
    std::vector<std::string> atoms;
    for (const Example& ex : examples)
      for (const auto& [atom, value] : ex.evidence) {
        (void)value;
        program.addQuery(atom);
        atoms.push_back(atom);
      }
    semap::logic::GroundingOptions g;
    g.learning = true;
    gp = program.ground(g);
    params = program.learnableParameters();
    clauses = program.learnableClauses();
    origins = program.factOrigins();
    semap::logic::TermStore st;
    for (const Example& ex : examples) {
      std::vector<semap::logic::EvidenceItem> items;
      for (const auto& [atom, value] : ex.evidence) {
        const std::string name = st.str(semap::logic::readTerm(st, atom));
        Literal lit = 0;
        for (const auto& q : gp.queries)
          if (q.name == name) lit = q.literal;
        EXPECT_NE(lit, 0) << name;
        items.push_back({lit, value});
      }
      std::vector<char> seen(gp.nodes.size(), 0);
      std::vector<int> stack, facts;
      for (const auto& it : items) stack.push_back(semap::logic::nodeOf(it.literal));
      while (!stack.empty()) {
        const auto n = static_cast<size_t>(stack.back());
        stack.pop_back();
        if (seen[n]) continue;
        seen[n] = 1;
        if (gp.nodes[n].kind == semap::logic::GroundNode::Kind::Fact) facts.push_back(gp.nodes[n].fact);
        for (Literal c : gp.nodes[n].children) stack.push_back(semap::logic::nodeOf(c));
      }
      evidence.push_back(items);
      reached.push_back(facts);
    }
  }

  // One iteration from `value`: returns the log-likelihood at `value`, and
  // sets `value` to the M-step's result.
  double iterate(std::vector<double>& value) {
    for (size_t f = 0; f < gp.facts.size(); ++f)
      if (origins[f].clause >= 0) {
        const int p = clauses[static_cast<size_t>(origins[f].clause)].parameters[static_cast<size_t>(origins[f].head)];
        if (p >= 0) gp.facts[f].probability = value[static_cast<size_t>(p)];
      }
    // an instance: a group, or a single fact (-1 - fact)
    auto instanceOf = [&](int f) {
      return gp.facts[static_cast<size_t>(f)].group >= 0 ? gp.facts[static_cast<size_t>(f)].group : -1 - f;
    };
    std::vector<double> count(params.size(), 0.0), none(clauses.size(), 0.0);
    double score = 0;
    for (size_t e = 0; e < evidence.size(); ++e) {
      double pe = 0;
      std::vector<double> joint(gp.facts.size(), 0.0);
      semap::testing::forEachWorld(gp,
                                   [&](double w, const std::vector<char>& factTrue, const std::vector<char>& value2) {
                                     if (!semap::testing::holds(value2, evidence[e])) return;
                                     pe += w;
                                     for (size_t f = 0; f < gp.facts.size(); ++f)
                                       if (factTrue[f]) joint[f] += w;
                                   });
      EXPECT_GT(pe, 0);
      score += std::log(pe);
      std::set<int> instances;
      for (int f : reached[e])
        if (origins[static_cast<size_t>(f)].clause >= 0) instances.insert(instanceOf(f));
      for (int inst : instances) {
        int clause = -1;
        double mass = 0;
        for (size_t f = 0; f < gp.facts.size(); ++f) {
          if (origins[f].clause < 0 || instanceOf(static_cast<int>(f)) != inst) continue;
          clause = origins[f].clause;
          const double post = joint[f] / pe;
          mass += post;
          const int p = clauses[static_cast<size_t>(clause)].parameters[static_cast<size_t>(origins[f].head)];
          if (p >= 0) count[static_cast<size_t>(p)] += post;
        }
        none[static_cast<size_t>(clause)] += std::max(0.0, 1 - mass);
      }
    }
    for (size_t c = 0; c < clauses.size(); ++c) {
      double fixedMass = 0, total = none[c];
      for (size_t h = 0; h < clauses[c].parameters.size(); ++h) {
        const int p = clauses[c].parameters[h];
        if (p < 0)
          fixedMass += clauses[c].fixed[h];
        else
          total += count[static_cast<size_t>(p)];
      }
      if (total <= 0) continue;
      for (int p : clauses[c].parameters)
        if (p >= 0) value[static_cast<size_t>(p)] = (1 - fixedMass) * count[static_cast<size_t>(p)] / total;
    }
    return score;
  }
};

void expectSameAsEnumeration(const std::string& model, const std::string& examplesText, const std::string& extraQueries,
                             size_t maxIterations) {
  LearningOptions options;
  options.maxIterations = maxIterations;
  const Learned l = learn(model, examplesText, options);
  EnumerationEm oracle(model, examplesOf(examplesText), extraQueries);
  ASSERT_EQ(oracle.params.size(), l.parameters.size());
  std::vector<double> value = l.result.initial;
  double previous = -1e300;
  for (size_t i = 0; i < l.result.iterations; ++i) {
    const double score = oracle.iterate(value);
    EXPECT_GE(score, previous - 1e-9) << "EM lowered the likelihood at iteration " << i + 1;
    previous = score;
  }
  std::vector<double> atEnd = value;
  const double finalScore = oracle.iterate(atEnd);
  for (size_t p = 0; p < value.size(); ++p)
    EXPECT_NEAR(l.result.values[p], value[p], 1e-9) << l.parameters[p].annotation;
  EXPECT_NEAR(l.result.logLikelihood, finalScore, 1e-9);
}

// a hidden cause of two noisy effects, one of them a probabilistic rule
TEST(Lfi, HiddenCauseMatchesEmByEnumeration) {
  expectSameAsEnumeration(
      "t(_)::cause.\nt(_)::effect1 :- cause.\nt(0.1)::leak.\neffect1 :- leak.\nt(_)::effect2 :- cause.\n",
      "evidence(effect1). evidence(effect2).\n---\nevidence(effect1). evidence(effect2, false).\n---\n"
      "evidence(effect1, false).\n---\nevidence(effect2).\n---\nevidence(effect1, false). evidence(effect2, false).\n",
      "", 60);
}

// an annotated disjunction whose heads matter to different examples, and
// one head no example needs: the ground program lacks it, so it gets its
// share of what the others leave (the oracle grounds it, and needs no share)
TEST(Lfi, HeadsAnExampleDoesNotReachGetTheirShare) {
  expectSameAsEnumeration(
      "t(_)::colour(red); t(_)::colour(green); t(_)::colour(blue); t(_)::colour(white).\n0.3::lamp.\n"
      "red_seen :- colour(red).\nbright :- colour(green), lamp.\nbright :- colour(blue).\n",
      "evidence(red_seen).\n---\nevidence(red_seen, false).\n---\nevidence(bright).\n---\nevidence(bright, false).\n"
      "---\nevidence(bright). evidence(red_seen, false).\n",
      "query(colour(white)).\n", 40);
}

// one parameter shared by the edges of a graph, learnt from paths
TEST(Lfi, SharedParameterOverGroundingsMatchesEmByEnumeration) {
  expectSameAsEnumeration(
      "link(a,b). link(b,c). link(a,c). link(c,d).\nt(_)::edge(X,Y) :- link(X,Y).\n"
      "path(X,Y) :- edge(X,Y).\npath(X,Y) :- edge(X,Z), path(Z,Y).\n",
      "evidence(path(a,c)). evidence(path(a,d), false).\n---\nevidence(path(a,d)).\n---\n"
      "evidence(path(a,c), false).\n---\nevidence(path(b,d)). evidence(edge(a,b), false).\n",
      "", 80);
}

// ---- the model written back ------------------------------------------------

TEST(Lfi, TheLearntModelReadsBackWithItsValues) {
  Program program;
  DiagnosticSink sink;
  const std::string model = "% a comment\nt(_)::a; 0.25::b :- c.\nc.\nt(0.4)::d.\nquery(d).\n";
  ASSERT_TRUE(program.loadString(model, sink, "m.pl"));
  ExactBackend backend = exactBackend();
  const LearningResult r = semap::logic::learnParameters(
      program, examplesOf("evidence(a).\n---\nevidence(a, false). evidence(d).\n---\nevidence(d, false).\n"), backend);
  Program reread;
  DiagnosticSink sink2;
  ASSERT_TRUE(reread.loadString(r.model, sink2, "learnt.pl")) << sink2.renderToString() << r.model;
  EXPECT_TRUE(reread.learnableParameters().empty()) << r.model;
  EXPECT_THAT(r.model, HasSubstr("query(d)"));                  // the model's own query stays
  EXPECT_THAT(r.model, ::testing::Not(HasSubstr("query(a)")));  // the examples' atoms do not
  reread.addQuery("a");
  const GroundProgram gp = reread.ground();
  for (const auto& f : gp.facts) {
    if (f.name == "a") {
      EXPECT_NEAR(f.probability, r.values[0], 1e-15);
    }
    if (f.name == "b") {
      EXPECT_NEAR(f.probability, 0.25, 1e-15);
    }
    if (f.name == "d") {
      EXPECT_NEAR(f.probability, r.values[1], 1e-15);
    }
  }
  EXPECT_NEAR(r.values[1], 0.5, 1e-9);  // d: once true, once false
}

// ---- bad input ----------------------------------------------------------------

std::string examplesError(const std::string& text) {
  DiagnosticSink sink;
  semap::logic::readExamplesText(text, sink, "ex.pl");
  return sink.hasErrors() ? sink.renderToString() : std::string();
}

TEST(Lfi, BadExamplesAreReportedWhereTheyAreWritten) {
  EXPECT_THAT(examplesError("evidence(a).\n---\nfoo(b).\n"), HasSubstr("ex.pl:3:1: error: an example holds evidence"));
  EXPECT_THAT(examplesError("evidence(p(X)).\n"),
              HasSubstr("ex.pl:1:1: error: the evidence of an example must be a ground atom"));
  const std::string twice = examplesError("evidence(a).\n  evidence(a, false).\n");
  EXPECT_THAT(twice, HasSubstr("ex.pl:2:3: error: 'a' is false here and true earlier in the same example"));
  EXPECT_THAT(twice, HasSubstr("ex.pl:1:1: note: the earlier evidence"));
  EXPECT_THAT(examplesError("evidence(a, maybe).\n"), HasSubstr("is neither true nor false"));
  EXPECT_THAT(examplesError("evidence(a.\n"), HasSubstr("ex.pl:1:"));
  // a missing full stop before a separator: the message quotes the lines as written
  const std::string noStop = examplesError("evidence(a)\n---\nevidence(b).\n");
  EXPECT_THAT(noStop, HasSubstr("ex.pl:3:1: error:"));
  EXPECT_THAT(noStop, HasSubstr("  evidence(b).\n"));
  EXPECT_THAT(noStop, ::testing::Not(HasSubstr("separator")));
  // the same atom in two examples is fine, and so are empty examples
  EXPECT_EQ(examplesError("evidence(a).\n---\n---\nevidence(a, false).\n"), "");
  EXPECT_EQ(examplesOf("evidence(a).\n---\n---\nevidence(a, false).\n").size(), 2u);
}

// The LogicError learning `model` from `examples` raises ({"", ""} if none): its class and message.
std::pair<std::string, std::string> learningError(const std::string& model, const std::string& examples) {
  Program program;
  DiagnosticSink sink;
  EXPECT_TRUE(program.loadString(model, sink, "m.pl")) << sink.renderToString();
  ExactBackend backend = exactBackend();
  try {
    semap::logic::learnParameters(program, examplesOf(examples), backend);
  } catch (const semap::logic::LogicError& e) {
    return {e.kind(), e.what()};
  }
  return {};
}

TEST(Lfi, EvidenceOnAPredicateTheModelLacksIsReportedInTheExample) {
  const auto [kind, message] =
      learningError("t(_)::a.\nb :- a.\n", "evidence(b).\n---\nevidence(b).\n  evidence(zzz(1)).\n");
  EXPECT_EQ(kind, "UnknownClause");
  EXPECT_THAT(message, HasSubstr("examples.pl:4:3: error: the model has no clause for 'zzz/1'"));
  // with unknown(fail) such evidence is false, as in inference
  Program failing;
  DiagnosticSink sink;
  ExactBackend backend = exactBackend();
  ASSERT_TRUE(failing.loadString(":- unknown(fail).\nt(_)::a.\nb :- a.\n", sink, "m.pl"));
  const LearningResult r =
      semap::logic::learnParameters(failing, examplesOf("evidence(b).\nevidence(zzz, false).\n"), backend);
  EXPECT_NEAR(r.values[0], 1.0, 1e-9);
}

TEST(Lfi, AnImpossibleExampleIsNamed) {
  const auto [kind, message] =
      learningError("t(_)::a.\nb :- a.\n", "evidence(a).\n---\nevidence(a). evidence(b, false).\n");
  EXPECT_EQ(kind, "InconsistentEvidenceError");
  EXPECT_THAT(message,
              HasSubstr("examples.pl:3:1: error: example 2 has probability 0 in the model at the start values"));
}

std::string modelError(const std::string& text) {
  Program program;
  DiagnosticSink sink;
  program.loadString(text, sink, "m.pl");
  return sink.hasErrors() ? sink.renderToString() : std::string();
}

TEST(Lfi, BadLearnableAnnotationsAreRefusedAtTheirClause) {
  EXPECT_THAT(modelError("a.\nt(1.5)::b.\n"),
              HasSubstr("m.pl:2:1: error: the start value of 't(1.5)' is not a number in [0, 1]"));
  EXPECT_THAT(modelError("t(_,x)::b.\n"), HasSubstr("a learnable probability is t(_) or t(P)"));
  EXPECT_THAT(modelError("p(0.2).\nt(_)::a; P::b :- p(P).\n"),
              HasSubstr("m.pl:2:1: error: an annotated disjunction with learnable heads (t(...)) needs a constant"));
  EXPECT_THAT(modelError("t(0.7)::a; t(0.6)::b.\n"), HasSubstr("sum to 1.29"));
  EXPECT_EQ(modelError("t(_)::a; t(0.6)::b; 0.4::c.\n"), "");

  Program program;
  DiagnosticSink sink;
  ASSERT_TRUE(program.loadString("0.5::a.\nquery(a).\n", sink, "m.pl"));
  ExactBackend backend = exactBackend();
  EXPECT_THROW(semap::logic::learnParameters(program, examplesOf("evidence(a).\n"), backend), semap::InputError);
  Program learnable;
  ASSERT_TRUE(learnable.loadString("t(_)::a.\nquery(a).\n", sink, "m.pl"));
  try {
    learnable.ground();
    FAIL() << "grounded a learnable probability without learning";
  } catch (const semap::logic::LogicError& e) {
    EXPECT_EQ(e.kind(), "InvalidValue");
    EXPECT_THAT(e.what(), HasSubstr("m.pl:1:1: error: 't(_)::a' is a learnable probability"));
  }
}

}  // namespace
