// Control: once/1, -> and ! under the distribution semantics. In each world
// they act as in Prolog; where the grounder cannot know which solution comes
// first in every world it refuses, never giving a wrong probability.

#include <gtest/gtest.h>

#include "corpus_util.hpp"

namespace semap::logic {
namespace {

// The probability of each query (world enumeration), or the error text.
std::map<std::string, double> probabilities(const std::string& text, std::string* error = nullptr) {
  std::map<std::string, double> out;
  Program p;
  DiagnosticSink sink;
  if (!p.loadString(text, sink, "c.pl")) {
    if (error) *error = sink.renderToString();
    else ADD_FAILURE() << sink.renderToString();
    return out;
  }
  try {
    GroundProgram gp = p.ground();
    auto probs = testing::bruteForce(gp);
    for (size_t i = 0; i < gp.queries.size(); ++i) out[gp.queries[i].name] = probs[i];
  } catch (const LogicError& e) {
    if (error) *error = e.what();
    else ADD_FAILURE() << e.what();
  }
  return out;
}

std::string errorOf(const std::string& text) {
  std::string error = "none";
  probabilities(text, &error);
  return error;
}

TEST(Control, DeterministicOnceCommitsToTheFirstSolution) {
  auto p = probabilities(
      "t :- once(member(X,[1,2])), X == 2.\n"
      "u :- once(member(X,[1,2])), X == 1.\n"
      "n(N) :- findall(X, once(member(X,[1,2,3])), L), length(L, N).\n"
      "query(t). query(u). query(n(_)).");
  EXPECT_EQ(p.count("t"), 1u);
  EXPECT_DOUBLE_EQ(p["t"], 0.0);
  EXPECT_DOUBLE_EQ(p["u"], 1.0);
  EXPECT_EQ(p.count("n(1)"), 1u) << "findall over once/1 has one solution";
  EXPECT_EQ(p.count("n(3)"), 0u);
}

TEST(Control, ProbabilisticOnce) {
  // one instance: once(G) holds in exactly the worlds where G does
  auto p = probabilities("0.3::a. 0.6::b. g :- a. g :- b. c :- once(g). query(c).");
  EXPECT_NEAR(p["c"], 1 - 0.7 * 0.4, 1e-12);
  // a deterministic first solution is the first in every world
  p = probabilities("p(1). 0.3::p(2). c(X) :- once(p(X)). query(c(_)).");
  EXPECT_DOUBLE_EQ(p["c(1)"], 1.0);
  EXPECT_EQ(p.count("c(2)"), 0u);
  // several instances, probabilistic: the first differs from world to world
  const std::string e = errorOf("0.3::p(1). 0.6::p(2).\nc(X) :- once(p(X)).\nquery(c(_)).");
  EXPECT_EQ(e.rfind("c.pl:2:14: error: the condition 'p(", 0), 0u) << e;  // at the condition
  EXPECT_NE(e.find("(ProbabilisticCondition)"), std::string::npos) << e;
}

TEST(Control, IfThenElseWithAProbabilisticCondition) {
  auto p = probabilities(
      "0.3::a. 0.6::b.\n"
      "c :- (a -> true ; true).\n"
      "d :- (a -> fail ; true).\n"
      "e :- (a -> b ; true).\n"
      "f :- (a -> true ; b).\n"
      "g(X) :- (a -> X = yes ; X = no).\n"
      "h :- (member(X, [1,2]), X > 1 -> true ; fail).\n"
      "query(c). query(d). query(e). query(f). query(g(_)). query(h).");
  EXPECT_NEAR(p["c"], 1.0, 1e-12);
  EXPECT_NEAR(p["d"], 0.7, 1e-12);
  EXPECT_NEAR(p["e"], 0.3 * 0.6 + 0.7, 1e-12);
  EXPECT_NEAR(p["f"], 0.3 + 0.7 * 0.6, 1e-12);
  EXPECT_NEAR(p["g(yes)"], 0.3, 1e-12);
  EXPECT_NEAR(p["g(no)"], 0.7, 1e-12);
  EXPECT_NEAR(p["h"], 1.0, 1e-12);
  // a condition that binds variables differently in different worlds
  const std::string e = errorOf("0.3::p(1). 0.6::p(2).\nq :- (p(X) -> X == 2 ; true).\nquery(q).");
  EXPECT_EQ(e.rfind("c.pl:2:7: error: the condition 'p(", 0), 0u) << e;
  EXPECT_NE(e.find("\\+"), std::string::npos) << e;
}

TEST(Control, ACertainAnswerFirstDerivedProbabilisticallyIsNotCommittedTo) {
  // p(1) is certain, but in the worlds without a Prolog finds p(2) first:
  // P(c) is 0.3, not 1, so the grounder must not commit to p(1)
  const std::string prog = "0.3::a.\np(X) :- a, X = 1.\np(2).\np(1).\n";
  std::string e = errorOf(prog + "c :- (p(X) -> X == 1 ; fail).\nquery(c).");
  EXPECT_EQ(e.rfind("c.pl:5:7: error: the condition 'p(", 0), 0u) << e;
  e = errorOf(prog + "c(X) :- p(X), !.\nquery(c(_)).");
  EXPECT_EQ(e.rfind("c.pl:5:15: error: a cut (!) after probabilistic goals", 0), 0u) << e;
  // through another table too
  e = errorOf(prog + "r(X) :- p(X).\nc :- once(r(X)), X == 1.\nquery(c).");
  EXPECT_NE(e.find("(ProbabilisticCondition)"), std::string::npos) << e;
}

TEST(Control, CutAfterProbabilisticGoalsIsRefused) {
  // reported at the cut, not at the clause's start or its last goal
  for (const auto& [text, at] : {std::pair<const char*, const char*>{"0.3::a.\np :- a, !.\np.\nquery(p).", "c.pl:2:9:"},
                                 {"0.3::a.\nq :- \\+ a, !, fail.\nq.\nquery(q).", "c.pl:2:12:"}}) {
    const std::string e = errorOf(text);
    EXPECT_EQ(e.rfind(std::string(at) + " error: a cut (!) after probabilistic goals", 0), 0u) << e;
    EXPECT_NE(e.find("library(cut)"), std::string::npos) << e;
    EXPECT_NE(e.find("(ProbabilisticCut)"), std::string::npos) << e;
  }
  // a cut before the probabilistic goals, or after deterministic ones, is exact
  auto p = probabilities(
      "0.3::a. n(1). n(2).\n"
      "p :- !, a.\np.\n"
      "q(X) :- n(X), !, a.\nq(3).\n"
      "query(p). query(q(_)).");
  EXPECT_NEAR(p["p"], 0.3, 1e-12);
  EXPECT_NEAR(p["q(1)"], 0.3, 1e-12);
  EXPECT_EQ(p.count("q(2)"), 0u);
  EXPECT_EQ(p.count("q(3)"), 0u);
}

}  // namespace
}  // namespace semap::logic

namespace semap::logic {
namespace {

// List and text predicates of ProbLog2's libraries a model may use (audit K),
// each in the mode it supports.
TEST(Library, ListAndTextPredicatesOfProbLogsLibraries) {
  auto p = probabilities(
      "a(R) :- nth0(1, [a,b,c], X, Rest), R = X-Rest.\n"
      "b(R) :- findall(I-X-Rest, nth1(I, [a,b], X, Rest), R).\n"
      "c :- is_set([a,b,c]).\n"
      "d :- is_set([a,b,a]).\n"
      "e :- subset([a,c], [a,b,c]).\n"
      "f :- same_length([1,2], [x,y]).\n"
      "g(N) :- proper_length([1,2,3], N).\n"
      "h(A) :- atomic_list_concat([a, 12, \"s\"], A).\n"
      "i(A) :- atomic_list_concat([x, y, z], '-', A).\n"
      "j :- X is log10(1000), X > 2.9999, X < 3.0001.\n"
      "query(a(_)). query(b(_)). query(c). query(d). query(e). query(f). query(g(_)). query(h(_)). query(i(_)).\n"
      "query(j).");
  EXPECT_DOUBLE_EQ(p["a(b-[a, c])"], 1.0);
  EXPECT_DOUBLE_EQ(p["b([1-a-[b], 2-b-[a]])"], 1.0);
  EXPECT_DOUBLE_EQ(p["c"], 1.0);
  EXPECT_DOUBLE_EQ(p["d"], 0.0);
  EXPECT_DOUBLE_EQ(p["e"], 1.0);
  EXPECT_DOUBLE_EQ(p["f"], 1.0);
  EXPECT_DOUBLE_EQ(p["g(3)"], 1.0);
  EXPECT_DOUBLE_EQ(p["h(a12s)"], 1.0);
  EXPECT_DOUBLE_EQ(p["i('x-y-z')"], 1.0);
  EXPECT_DOUBLE_EQ(p["j"], 1.0);
  EXPECT_NE(errorOf("a :- X is log10(0). query(a).").find("log10 of a non-positive number"), std::string::npos);
}

// The text predicates of SWI-Prolog that ProbLog models use, by code points
// (so 'héllo' has 5), library(apply)'s convlist/scanl/foldl/6 in ProbLog2's
// definitions, library(string), and erf/lgamma/gamma.
TEST(Library, TextApplyAndMathPredicates) {
  auto p = probabilities(
      "dbl(X, Y) :- X > 1, Y is X * 2.\n"
      "add(X, A0, A) :- A is A0 + X.\n"
      "mul3(A, B, C, S0, S) :- S is S0 + A * B * C.\n"
      "cmp(X, O) :- compare(O, X, 2).\n"
      "r(1, L) :- findall(B-S, sub_atom(abc, B, 2, _, S), L).\n"
      "r(2, B) :- sub_atom(hello_world, B, _, 0, world).\n"
      "r(3, X) :- upcase_atom('h\xc3\xa9llo', X).\n"
      "r(4, X) :- string_concat(\"ab\", \"cd\", X).\n"
      "r(5, L) :- findall(X+Y, string_concat(X, Y, \"ab\"), L).\n"
      "r(6, N) :- string_length(\"h\xc3\xa9llo\", N).\n"
      "r(7, L) :- string_chars(\"abc\", L).\n"
      "r(8, L) :- split_string(\"a,b,,c \", \",\", \" \", L).\n"
      "r(9, T) :- term_string(T, \"g(1, [a,b])\").\n"
      "r(10, A) :- format(atom(A), \"~w and ~a: ~d, ~2f~~\", [f(x), abc, 42, 3.14159]).\n"
      "r(11, X) :- X is round(1000 * (erf(0.5) + lgamma(5) + gamma(5))).\n"
      "r(12, L) :- convlist(dbl, [1,2,3], L).\n"
      "r(13, L) :- scanl(add, [1,2,3], 0, L).\n"
      "r(14, X) :- join('-', [a, b, 1], X).\n"
      "r(15, X) :- str2lst(abc, X).\n"
      "r(16, yes) :- subsumes_term(f(_), f(a)), \\+ subsumes_term(f(a), f(_)).\n"
      "r(17, E) :- T = f(A, _, A), numbervars(T, 0, E).\n"
      "r(18, C) :- format(codes(C), \"~s\", [\"hi\"]).\n"
      "r(19, X) :- sub_string(\"hello\", 1, 3, _, X).\n"
      "r(20, X) :- foldl(mul3, [1,2], [3,4], [5,6], 0, X).\n"
      "r(21, L-E-G) :- partition(cmp, [1,2,3,2], L, E, G).\n"
      "r(22, N) :- findall(S, sub_atom('h\xc3\xa9', _, _, _, S), L), length(L, N).\n"
      "query(r(_, _)).");
  for (const std::string expected : {"r(1,[0-ab, 1-bc])",
                                     "r(2,6)",
                                     "r(3,'H\xc3\xa9LLO')",
                                     "r(4,\"abcd\")",
                                     "r(5,[\"\"+\"ab\", \"a\"+\"b\", \"ab\"+\"\"])",
                                     "r(6,5)",
                                     "r(7,[a, b, c])",
                                     "r(8,[\"a\", \"b\", \"\", \"c\"])",
                                     "r(9,g(1,[a, b]))",
                                     "r(10,'f(x) and abc: 42, 3.14~')",
                                     "r(11,27699)",
                                     "r(12,[4, 6])",
                                     "r(13,[1, 3, 6])",
                                     "r(14,'a-b-1')",
                                     "r(15,[a, b, c])",
                                     "r(16,yes)",
                                     "r(17,2)",
                                     "r(18,[104, 105])",
                                     "r(19,\"ell\")",
                                     "r(20,63)",
                                     "r(21,[1]-[2, 2]-[3])",
                                     "r(22,6)"})
    EXPECT_DOUBLE_EQ(p[expected], 1.0) << expected;
  EXPECT_EQ(p.size(), 22u);
  EXPECT_NE(errorOf("a :- format(\"~w ~w\", [x]). query(a).").find("not enough arguments for the directive ~w"),
            std::string::npos);
  EXPECT_NE(errorOf("a :- format(\"~w\", [x, y]). query(a).").find("1 argument(s) left over"), std::string::npos);
  EXPECT_NE(errorOf("a :- format(\"~t~w\", [x]). query(a).").find("the directive ~t"), std::string::npos);
  EXPECT_NE(errorOf("a :- format(foo(X), \"x\", []). query(a).").find("format/3: the output must be"),
            std::string::npos);
  EXPECT_NE(errorOf("a :- X is lgamma(0). query(a).").find("lgamma of a non-positive integer"), std::string::npos);
}

// What audit L found against SWI-Prolog: ~w does not quote, split_string/4
// strips the whole string first, [] is the empty text where a list is
// expected, ~Nd places a decimal point, atom_codes/2 and friends go by code
// points, join/3 writes compound terms.
TEST(Library, TextPredicatesAgreeWithSwiProlog) {
  auto p = probabilities(
      "r(1, A) :- format(atom(A), \"~w-~w-~p ~q\", ['hello world', \"str\", 'B', 'B']).\n"
      "r(2, L) :- split_string(\"  a b  \", \" \", \" \", L).\n"
      "r(3, L) :- split_string(\"/home//jan\", \"/\", \"\", L).\n"
      "r(4, L) :- split_string(\"  \", \" \", \" \", L).\n"
      "r(5, S) :- string_chars(S, []).\n"
      "r(6, A) :- atom_codes(A, []).\n"
      "r(7, N) :- string_length([], N).\n"
      "r(8, A) :- format(atom(A), \"~2d ~2d ~D\", [1234, -5, 1234567]).\n"
      "r(9, L) :- atom_codes('\xc3\xa9', L).\n"
      "r(10, A) :- atom_codes(A, [104, 233]), atom_length(A, 2).\n"
      "r(11, C) :- char_code('\xc3\xa9', C).\n"
      "r(12, S) :- join('-', [a, f(x), 1], S).\n"
      "r(13, N) :- str2lst('h\xc3\xa9llo', L), length(L, N).\n"
      "r(14, ok) :- forall(member(T, [a - -1, 1 + -2.5, f((p :- q)), g((a ; b), (c -> d))]),\n"
      "                    (term_to_atom(T, A), term_to_atom(T2, A), T2 == T)).\n"
      "query(r(_, _)).");
  for (const std::string expected :
       {"r(1,'hello world-str-B \\'B\\'')", "r(2,[\"a\", \"b\"])", "r(3,[\"\", \"home\", \"\", \"jan\"])",
        "r(4,[\"\"])", "r(5,\"\")", "r(6,'')", "r(7,0)", "r(8,'12.34 -0.05 1,234,567')", "r(9,[233])",
        "r(10,h\xc3\xa9)", "r(11,233)", "r(12,'a-f(x)-1')", "r(13,5)", "r(14,ok)"})
    EXPECT_DOUBLE_EQ(p[expected], 1.0) << expected;
  EXPECT_EQ(p.size(), 14u);
}

// Directives that would change the program's meaning are said, not dropped
// silently (audit K); declarations that change nothing stay quiet.
TEST(Library, DirectivesThatChangeMeaningAreWarnedAbout) {
  Program p;
  DiagnosticSink sink;
  ASSERT_TRUE(
      p.loadString(":- initialization(main).\n:- set_prolog_flag(double_quotes, codes).\n"
                   ":- discontiguous(a/0).\n:- dynamic(b/1).\na.\nquery(a).\n",
                   sink, "d.pl"));
  const std::string text = sink.renderToString();
  EXPECT_NE(text.find("d.pl:1:1: warning: the directive 'initialization(main)' is ignored: initialization goals"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("d.pl:2:1: warning: the directive 'set_prolog_flag(double_quotes,codes)' is ignored"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("d.pl:3:"), std::string::npos) << text;
  EXPECT_EQ(text.find("d.pl:4:"), std::string::npos) << text;
}

}  // namespace
}  // namespace semap::logic
