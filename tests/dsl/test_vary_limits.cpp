// `semap run --vary PARAM=...` values are checked up front against the
// limits the world language puts on the setting they replace.

#include <gtest/gtest.h>

#include <string>

#include "semap/coordinate/experiment.hpp"
#include "semap/core/error.hpp"

namespace {

const std::string kStatic = std::string(SEMAP_SOURCE_DIR) + "/examples/apartment/static.world";

std::string refusal(const std::string& parameter, double value) {
  semap::coordinate::ExperimentOptions options;
  options.quiet = true;
  options.plots = false;
  options.outDir = ::testing::TempDir() + "/semap_vary_limits";
  try {
    // a good value first: the bad one is refused before anything runs
    const double good = parameter == "budget" ? 12 : 0.5;
    semap::coordinate::runSensitivity(kStatic, options, parameter, {good, value}, 1);
  } catch (const semap::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(VaryLimits, AValueTheWorldFileCouldNotHoldIsRefusedNamingTheOption) {
  EXPECT_NE(refusal("detection", 2).find("--vary detection: 2 is not a probability"), std::string::npos)
      << refusal("detection", 2);
  EXPECT_NE(refusal("false_positive", -0.1).find("--vary false_positive: -0.1 is not a probability"),
            std::string::npos);
  EXPECT_NE(refusal("reference_volume", 0).find("--vary reference_volume: 0"), std::string::npos);
  EXPECT_NE(refusal("commit_reward", -1).find("--vary commit_reward: -1"), std::string::npos);
  EXPECT_NE(refusal("decay", -0.01).find("--vary decay: -0.01"), std::string::npos);
  EXPECT_NE(refusal("budget", 2.5).find("--vary budget: 2.5"), std::string::npos);
}

}  // namespace
