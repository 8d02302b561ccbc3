// The grounding limits on recursion whose answers grow by unbound variables:
// the answer count stays small while time and memory grow with its square.

#include <gtest/gtest.h>

#include "corpus_util.hpp"

namespace semap::logic {
namespace {

std::string groundingError(const std::string& text, size_t maxAnswers) {
  GroundingOptions options;
  options.maxAnswers = maxAnswers;
  return testing::groundingError(text, "l.pl", options);
}

TEST(Limits, FindallOverAnEndlessGeneratorStopsAtTheLimit) {
  // found by fuzzing: it grew past 2.5 GB in 30 s, --max-answers or not
  const std::string m = groundingError("p(L) :- findall(X, between(1, inf, X), L).\nquery(p(_)).\n", 1000);
  EXPECT_EQ(m.rfind("GroundingError: l.pl:1:20: error: findall/3 collected more than 1000 solutions of "
                    "'between(1,inf,",
                    0),
            0u)
      << m;
  EXPECT_NE(m.find("--max-answers"), std::string::npos) << m;
  // a finite one under the limit is fine
  EXPECT_EQ(groundingError("p(N) :- findall(X, between(1, 500, X), L), length(L, N).\nquery(p(_)).\n", 1000), "none");
}

TEST(Limits, EverLongerListsOfVariablesStopAtTheLimit) {
  // member(a, L) with L unbound tables [a|_], [_,a|_], ...; len(L, 2) tables
  // len(_, _) with lists of every length. Both ran for minutes without output.
  const std::string m = groundingError("q :- member(a, L), fail.\nquery(q).", 20000);
  // at the user's call, naming the library predicate it happened in
  EXPECT_EQ(m.rfind("GroundingError: l.pl:1:6:", 0), 0u) << m;
  EXPECT_NE(m.find("(inside the library's member/2)"), std::string::npos) << m;
  EXPECT_NE(m.find("grounding stored more than 10000 variables"), std::string::npos) << m;
  EXPECT_NE(m.find("(predicate member/2)"), std::string::npos) << m;
  EXPECT_NE(m.find("--max-answers"), std::string::npos) << m;
  EXPECT_LT(m.size(), 800u);
  const std::string l =
      groundingError("len([],0).\nlen([_|T],N) :- len(T,M), N is M+1.\nq :- len(L,2).\nquery(q).", 20000);
  EXPECT_EQ(l.rfind("GroundingError: l.pl:2:1: error: grounding stored more than 10000 variables", 0), 0u) << l;
  EXPECT_NE(l.find("(predicate len/2)"), std::string::npos) << l;
  // the same predicates on a short list of variables are fine (each call stores
  // the rest of the list: n^2/2 variables for n)
  EXPECT_EQ(groundingError("len([],0).\nlen([_|T],N) :- len(T,M), N is M+1.\n"
                           "q :- length(L, 60), len(L, 60).\nquery(q).",
                           20000),
            "none");
}

}  // namespace
// Terms are finite: X = f(X) fails (the occurs check), in a body, through a
// head or in a builtin, instead of a cyclic term that crashed everything that
// walks terms (found by fuzzing: printing, comparing, copying or tabling it
// overflowed the stack; a cyclic list made length/2 run for ever).
TEST(Limits, AVariableIsNeverBoundToATermThatHoldsIt) {
  auto probability = [](const std::string& text) -> std::string {
    Program p;
    DiagnosticSink sink;
    if (!p.loadString(text, sink, "c.pl")) return sink.renderToString();
    const GroundProgram g = p.ground();
    const auto probs = testing::bruteForce(g);
    return probs.empty() ? "no query" : std::to_string(probs[0]);
  };
  EXPECT_EQ(probability("a :- X = f(X).\nquery(a).\n"), "0.000000");
  EXPECT_EQ(probability("a(X) :- X = f(X).\nb :- a(_).\nquery(b).\n"), "0.000000");
  EXPECT_EQ(probability("p(X, f(X)).\na :- p(Y, Y).\nquery(a).\n"), "0.000000");  // through a head
  EXPECT_EQ(probability("a :- X = [a|X], length(X, _).\nquery(a).\n"), "0.000000");
  EXPECT_EQ(probability("a :- X = f(Y), Y = g(X).\nquery(a).\n"), "0.000000");
  EXPECT_EQ(probability("a :- \\+ X = f(X).\nquery(a).\n"), "1.000000");
  // sharing is no cycle, and is walked once per shared subterm: 60 levels of
  // f(X, X) are 2^60 paths
  std::string shared = "a :- X0 = z";
  for (int k = 1; k <= 60; ++k)
    shared += ", X" + std::to_string(k) + " = f(X" + std::to_string(k - 1) + ", X" + std::to_string(k - 1) + ")";
  EXPECT_EQ(probability(shared + ", Y = X60, Y = X60.\nquery(a).\n"), "1.000000");
}

// Builtins that make terms keep the grounding limit and the heap's arity.
TEST(Limits, LengthAndFunctorKeepTheLimits) {
  EXPECT_EQ(groundingError("a :- length(_, 100000000).\nquery(a).\n", 1000)
                .rfind("GroundingError: l.pl:1:6: error: length/2 of a list of more than 1000 elements", 0),
            0u);
  EXPECT_EQ(groundingError("a :- length(L, 500), length(L, 500).\nquery(a).\n", 1000), "none");
  EXPECT_NE(groundingError("a :- functor(_, f, 100000000).\nquery(a).\n", 1000).find("more than 65535"),
            std::string::npos);
  EXPECT_NE(groundingError("a(T) :- functor(T, f, -1).\nquery(a(_)).\n", 1000).find("DomainError"), std::string::npos);
  EXPECT_EQ(groundingError("a(T) :- functor(T, f, 3).\nquery(a(_)).\n", 1000), "none");
}

}  // namespace semap::logic
