#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "semap/core/error.hpp"
#include "semap/plugin/parameters.hpp"
#include "semap/plugin/plugin.hpp"

using namespace semap;
using ::testing::HasSubstr;

TEST(Parameters, ParseAndCheckEachType) {
  ParamValue v;
  auto b = ParamSpec::boolean("verbose", false, "");
  EXPECT_FALSE(parseParam(b, "yes", v));
  EXPECT_EQ(std::get<bool>(v), true);
  EXPECT_THAT(*parseParam(b, "maybe", v), HasSubstr("expects a boolean"));

  auto i = ParamSpec::integer("depth", 3, 1, 10, "");
  EXPECT_FALSE(parseParam(i, "7", v));
  EXPECT_EQ(std::get<int64_t>(v), 7);
  EXPECT_THAT(*parseParam(i, "7.5", v), HasSubstr("expects an integer"));
  EXPECT_THAT(*parseParam(i, "11", v), HasSubstr("parameter 'depth' = 11 is out of range [1, 10]"));
  EXPECT_THAT(*parseParam(i, "99999999999999999999", v), HasSubstr("does not fit"));

  auto r = ParamSpec::real("epsilon", 1e-3, 0.0, std::nullopt, "");
  EXPECT_FALSE(parseParam(r, "0.25", v));
  EXPECT_EQ(std::get<double>(v), 0.25);
  EXPECT_FALSE(parseParam(r, "inf", v));
  EXPECT_TRUE(std::isinf(std::get<double>(v)));
  EXPECT_THAT(*parseParam(r, "-1", v), HasSubstr("out of range [0, inf]"));
  EXPECT_THAT(*parseParam(r, "nan", v), HasSubstr("nan"));
  EXPECT_THAT(*parseParam(r, "abc", v), HasSubstr("expects a real number"));

  auto c = ParamSpec::choice("backup", "exact", {"exact", "sampled"}, "");
  EXPECT_FALSE(parseParam(c, "\"sampled\"", v));
  EXPECT_EQ(std::get<std::string>(v), "sampled");
  EXPECT_THAT(*parseParam(c, "sampld", v), HasSubstr("did you mean 'sampled'?"));
}

TEST(Parameters, CheckConvertsIntToRealOnly) {
  auto r = ParamSpec::real("x", 0.5, 0.0, 1.0, "");
  ParamValue v = int64_t{1};
  EXPECT_FALSE(checkParam(r, v));
  EXPECT_TRUE(std::holds_alternative<double>(v));
  auto i = ParamSpec::integer("n", 1, std::nullopt, std::nullopt, "");
  ParamValue d = 1.0;
  EXPECT_THAT(*checkParam(i, d), HasSubstr("expects an integer, got the real number 1.0"));
  auto s = ParamSpec::string("name", "x", "");
  ParamValue t = true;
  EXPECT_THAT(*checkParam(s, t), HasSubstr("expects a string, got the boolean true"));
}

TEST(Parameters, ToStringWritesConfigSyntax) {
  EXPECT_EQ(toString(ParamValue(true)), "true");
  EXPECT_EQ(toString(ParamValue(int64_t{-3})), "-3");
  EXPECT_EQ(toString(ParamValue(5.0)), "5.0");
  EXPECT_EQ(toString(ParamValue(0.1)), "0.1");
  EXPECT_EQ(toString(ParamValue(std::string("a\"b"))), "\"a\\\"b\"");
  EXPECT_EQ(toString(ParamType::Choice), "choice");
}

TEST(Parameters, ParamSetDefaultsAndTypedAccess) {
  ParamSet set({ParamSpec::integer("n", 4, 0, 10, ""), ParamSpec::real("x", 0.5, 0, 1, ""),
                ParamSpec::string("s", "hi", "")});
  EXPECT_EQ(set.getInt("n"), 4);
  EXPECT_EQ(set.getReal("n"), 4.0);  // Int reads as Real
  EXPECT_EQ(set.getString("s"), "hi");
  EXPECT_THROW(set.getBool("n"), Error);
  try {
    set.getInt("m");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("parameter 'm' is not declared (declared: n, s, x); did you mean 'n'?"));
  }
}

TEST(Category, ParsesAndSuggests) {
  EXPECT_EQ(parseCategory("inference"), Category::Inference);
  EXPECT_EQ(toString(Category::Partitioner), "partitioner");
  try {
    parseCategory("solvr");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("did you mean 'solver'?"));
  }
}
