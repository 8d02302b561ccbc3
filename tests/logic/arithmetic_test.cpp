// Arithmetic: 64-bit integers never wrap or trap (overflow is an evaluation
// error at the clause, out-of-range literals a parse error at the literal),
// and the integer functions follow ProbLog2 (Python) where they differ from ISO.

#include <gtest/gtest.h>

#include "corpus_util.hpp"
#include "semap/logic/reader.hpp"

namespace semap::logic {
namespace {

// The value of X in `v(X) :- X is Expr.`, or the error text.
std::string value(const std::string& expr) {
  Program p;
  DiagnosticSink sink;
  if (!p.loadString("v(X) :- X is " + expr + ".\nquery(v(_)).", sink, "a.pl")) return sink.renderToString();
  try {
    GroundProgram gp = p.ground();
    if (gp.queries.size() != 1) return "queries: " + std::to_string(gp.queries.size());
    const std::string& n = gp.queries[0].name;  // v(Value)
    return n.substr(2, n.size() - 3);
  } catch (const LogicError& e) {
    return e.what();
  }
}

bool overflows(const std::string& expr, const std::string& function) {
  const std::string text = value(expr);
  const bool ok = text.rfind("a.pl:1:9: error: integer overflow in '" + function + "'", 0) == 0 &&
                  text.find("(EvaluationError)") != std::string::npos;
  if (!ok) ADD_FAILURE() << expr << " gave " << text;
  return ok;
}

TEST(Arithmetic, IntegerOverflowIsAnErrorNotAWrapOrATrap) {
  // each of these trapped (SIGFPE) or wrapped silently
  EXPECT_TRUE(overflows("(-9223372036854775807-1) // -1", "///2"));
  EXPECT_TRUE(overflows("(-9223372036854775807-1) div -1", "div/2"));
  EXPECT_TRUE(overflows("2**100", "**/2"));
  EXPECT_TRUE(overflows("2^64", "^/2"));
  EXPECT_TRUE(overflows("10**20", "**/2"));
  EXPECT_TRUE(overflows("1<<70", "<</2"));
  EXPECT_TRUE(overflows("1<<63", "<</2"));
  EXPECT_TRUE(overflows("9223372036854775807+1", "+/2"));
  EXPECT_TRUE(overflows("-9223372036854775807-2", "-/2"));
  EXPECT_TRUE(overflows("4611686018427387904*2", "*/2"));
  EXPECT_TRUE(overflows("-(-9223372036854775808)", "-/1"));
  EXPECT_TRUE(overflows("abs(-9223372036854775808)", "abs/1"));
  EXPECT_TRUE(overflows("integer(1.0e30)", "integer/1"));
  EXPECT_TRUE(overflows("truncate(-1.0e19)", "truncate/1"));
  EXPECT_TRUE(overflows("floor(9.3e18)", "floor/1"));
  EXPECT_TRUE(overflows("gcd(-9223372036854775808, 0)", "gcd/2"));
  EXPECT_NE(value("integer(inf)").find("non-finite"), std::string::npos);
  EXPECT_NE(value("round(nan)").find("non-finite"), std::string::npos);
  // by -1 is fine where the result fits
  EXPECT_EQ(value("(-9223372036854775807-1) mod -1"), "0");
  EXPECT_EQ(value("(-9223372036854775807-1) rem -1"), "0");
  EXPECT_EQ(value("7 // -1"), "-7");
  // the limits themselves are fine
  EXPECT_EQ(value("9223372036854775806+1"), "9223372036854775807");
  EXPECT_EQ(value("-9223372036854775807-1"), "-9223372036854775808");
  EXPECT_EQ(value("2**62"), "4611686018427387904");
  EXPECT_EQ(value("(-2)**63"), "-9223372036854775808");
  EXPECT_EQ(value("1**1000000000000"), "1");  // by squaring: no loop of 10^12 steps
  EXPECT_EQ(value("(-1)**1000000000001"), "-1");
  EXPECT_EQ(value("1<<62"), "4611686018427387904");
  EXPECT_EQ(value("-1<<63"), "-9223372036854775808");
  EXPECT_EQ(value("5>>70"), "0");
  EXPECT_EQ(value("-5>>70"), "-1");
  EXPECT_NE(value("1<<(-1)").find("negative shift count"), std::string::npos);
  EXPECT_NE(value("0**(-1)").find("division by zero"), std::string::npos);
  EXPECT_NE(value("msb(0)").find("msb of a non-positive integer"), std::string::npos);
}

TEST(Arithmetic, IntegerFunctionsFollowProblog2) {
  // ProbLog2 evaluates with Python: // and div floor, mod and rem are both %
  // (the sign of the divisor), integer/1 is int() (truncating), round/1 rounds
  // halves to even
  EXPECT_EQ(value("-7 // 2"), "-4");
  EXPECT_EQ(value("7 // -2"), "-4");
  EXPECT_EQ(value("7 // 2"), "3");
  EXPECT_EQ(value("-8 // 2"), "-4");
  EXPECT_EQ(value("-7 div 2"), "-4");
  EXPECT_EQ(value("-7 mod 2"), "1");
  EXPECT_EQ(value("7 mod -2"), "-1");
  EXPECT_EQ(value("-7 rem 2"), "1");
  EXPECT_EQ(value("7 rem -2"), "-1");
  EXPECT_EQ(value("round(2.5)"), "2");
  EXPECT_EQ(value("round(3.5)"), "4");
  EXPECT_EQ(value("round(-2.5)"), "-2");
  EXPECT_EQ(value("round(2.6)"), "3");
  EXPECT_EQ(value("round(-0.4)"), "0");
  EXPECT_EQ(value("integer(2.5)"), "2");
  EXPECT_EQ(value("integer(2.7)"), "2");
  EXPECT_EQ(value("integer(-2.7)"), "-2");
  EXPECT_EQ(value("truncate(-2.5)"), "-2");
}

TEST(Arithmetic, IntegerLiteralsBeyond64BitsAreAParseError) {
  auto load = [](const std::string& text) {
    Program p;
    DiagnosticSink sink;
    p.loadString(text, sink, "n.pl");
    return sink.renderToString();
  };
  std::string e = load("a(1).\nb(X) :- X =    100000000000000000000.\n");
  EXPECT_NE(e.find("n.pl:2:16"), std::string::npos) << e;
  EXPECT_NE(e.find("the integer 100000000000000000000 is out of range"), std::string::npos) << e;
  e = load("b(9223372036854775808).\n");
  EXPECT_NE(e.find("n.pl:1:3"), std::string::npos) << e;
  e = load("b(0xFFFFFFFFFFFFFFFFFF).\n");
  EXPECT_NE(e.find("n.pl:1:3"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  // the most negative integer is read exactly, not as a float
  TermStore st;
  const TermId m = readTerm(st, "-9223372036854775808");
  ASSERT_EQ(st.tag(m), TermTag::Int);
  EXPECT_EQ(st.intValue(m), INT64_MIN);
  EXPECT_EQ(st.intValue(readTerm(st, "9223372036854775807")), INT64_MAX);
  EXPECT_EQ(load("b(-9223372036854775808). b(9223372036854775807)."), "");
}

}  // namespace
}  // namespace semap::logic
