// Cassandra writer: write then read gives the same model, on every benchmark.

#include <gtest/gtest.h>

#include "semap/pomdp/factored.hpp"
#include "semap/pomdp/io.hpp"

using namespace semap::pomdp;

namespace {

void expectSameModel(const Model& a, const Model& b) {
  ASSERT_EQ(a.numStates(), b.numStates());
  ASSERT_EQ(a.numActions(), b.numActions());
  ASSERT_EQ(a.numObservations(), b.numObservations());
  EXPECT_EQ(a.discount, b.discount);
  EXPECT_TRUE(a.initialBelief.isApprox(b.initialBelief, 1e-14));
  EXPECT_TRUE(a.reward.isApprox(b.reward, 1e-14));
  for (int k = 0; k < a.numActions(); ++k) {
    EXPECT_TRUE(Eigen::MatrixXd(a.transition[k]).isApprox(Eigen::MatrixXd(b.transition[k]), 1e-14)) << "T " << k;
    EXPECT_TRUE(Eigen::MatrixXd(a.observation[k]).isApprox(Eigen::MatrixXd(b.observation[k]), 1e-14)) << "O " << k;
    EXPECT_EQ(a.transition[k].nonZeros(), b.transition[k].nonZeros());
  }
}

}  // namespace

TEST(PomdpWriter, RoundTripsTheSmallBenchmarks) {
  for (const char* f : {"tiger.95.POMDP", "paint.95.POMDP", "parr95.95.POMDP", "network.POMDP", "4x3.95.POMDP",
                        "hallway.POMDP", "RockSample_4_4.pomdp"}) {
    SCOPED_TRACE(f);
    Model a = readPomdpFile(std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/" + f);
    const std::string text = toPomdpString(a);
    Model b = parsePomdp(text, a.name);
    expectSameModel(a, b);
    EXPECT_EQ(a.stateNames, b.stateNames);
    EXPECT_EQ(a.actionNames, b.actionNames);
  }
}

TEST(PomdpWriter, IllegalNamesAreMadeLegalAndIrIsFlattened) {
  FactoredModel fm;
  int x = fm.addStateFactor("x", {"a", "b"});
  int o = fm.addObservationFactor("see", {"a", "b"});
  int look = fm.addAction("look");
  fm.transition(look, x) = ConditionalTable::identity(x, 2);
  fm.observationTable(look, o) = ConditionalTable{{x}, {0.8, 0.2, 0.2, 0.8}};
  fm.rewards.push_back({look, {}, {-1}});
  fm.informationRewards.push_back(InformationRewardSpec::commit(fm, "commit_x", x, 1, 9));
  Model m = toFlat(fm);
  Model back = parsePomdp(toPomdpString(m), "m");
  EXPECT_EQ(back.stateNames[0], "x_a");
  EXPECT_EQ(back.numActions(), 3);
  EXPECT_EQ(back.actionNames[1], "look_commit_x_a");
  Model flat = flattenInformationRewards(m);
  EXPECT_TRUE(back.reward.isApprox(flat.reward));
}
