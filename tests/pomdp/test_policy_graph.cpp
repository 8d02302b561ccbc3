// The policy graph (semap graph): the beliefs a policy reaches from b0.

#include <gtest/gtest.h>

#include <sstream>

#include "semap/core/error.hpp"
#include "semap/pomdp/io.hpp"
#include "semap/pomdp/policy_graph.hpp"
#include "tiger_fixtures.hpp"

using namespace semap;
using namespace semap::pomdp;
using namespace semap::pomdp::fixtures;

namespace {

double outgoing(const PolicyGraph& g, int node) {
  double sum = 0;
  for (const auto& e : g.edges)
    if (e.from == node) sum += e.probability;
  return sum;
}

}  // namespace

TEST(PolicyGraph, TigerListensTwiceThenOpensAndComesBackToTheStart) {
  const Model m = tiger();
  const PolicyGraph g = buildPolicyGraph(m, thresholdPolicy(), m.initialBelief);
  // b0, 0.85 either side, 0.97 either side; an open resets to b0 (one node)
  ASSERT_EQ(g.nodes.size(), 5u);
  EXPECT_EQ(m.actionNames[g.nodes[0].action], "listen");
  int opens = 0;
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    EXPECT_NEAR(outgoing(g, static_cast<int>(i)), 1.0, 1e-12) << "node " << i;
    const std::string a = m.actionNames[g.nodes[i].action];
    if (a != "listen") {
      ++opens;
      EXPECT_GT(g.nodes[i].belief.maxCoeff(), 0.9);
      for (const auto& e : g.edges)
        if (e.from == static_cast<int>(i)) {
          EXPECT_EQ(e.to, 0) << "an open resets to the start";
        }
    }
  }
  EXPECT_EQ(opens, 2);
  EXPECT_EQ(g.droppedProbability, 0);
  EXPECT_FALSE(g.truncated);
}

TEST(PolicyGraph, DepthBranchAndNodeLimits) {
  const Model m = tiger();
  PolicyGraphOptions o;
  o.maxDepth = 1;
  PolicyGraph g = buildPolicyGraph(m, thresholdPolicy(), m.initialBelief, o);
  ASSERT_EQ(g.nodes.size(), 3u);
  EXPECT_TRUE(g.nodes[0].expanded);
  EXPECT_FALSE(g.nodes[1].expanded);
  EXPECT_FALSE(g.nodes[2].expanded);
  o = {};
  o.maxBranch = 1;  // the likeliest observation only: tiger-left and tiger-right tie at b0, the first wins
  g = buildPolicyGraph(m, thresholdPolicy(), m.initialBelief, o);
  for (size_t i = 0; i < g.nodes.size(); ++i)
    if (g.nodes[i].expanded) {
      EXPECT_LE(outgoing(g, static_cast<int>(i)), 0.75 + 1e-9);
    }
  EXPECT_NEAR(g.droppedProbability, 0.5, 1e-12);
  o = {};
  o.minProbability = 0.3;  // 0.255 (hearing the other side after one listen) is dropped
  g = buildPolicyGraph(m, thresholdPolicy(), m.initialBelief, o);
  EXPECT_EQ(g.nodes.size(), 5u);
  EXPECT_NEAR(g.droppedProbability, 0.255, 0.001);
  o = {};
  o.maxNodes = 2;
  g = buildPolicyGraph(m, thresholdPolicy(), m.initialBelief, o);
  EXPECT_EQ(g.nodes.size(), 2u);
  EXPECT_TRUE(g.truncated);
}

TEST(PolicyGraph, DotNamesTheActionsCommitsAndObservations) {
  Model m = tiger();
  m.informationRewards.push_back(tigerCommitFactor());
  m.name = "ti\"ger";
  const PolicyGraph g = buildPolicyGraph(m, thresholdPolicy(), m.initialBelief);
  std::ostringstream dot;
  writePolicyGraphDot(m, g, dot);
  const std::string text = dot.str();
  EXPECT_EQ(text.rfind("digraph \"ti\\\"ger\" {", 0), 0u) << text;
  EXPECT_NE(text.find("n0 [label=\"listen\\nV = "), std::string::npos) << text;
  // at 0.97 the belief passes beta = 0.9: the commit is taken there, and only there
  EXPECT_NE(text.find("commit_tiger = left"), std::string::npos) << text;
  EXPECT_NE(text.find("commit_tiger = right"), std::string::npos) << text;
  EXPECT_NE(text.find("n0 -> n1 [label=\"tiger-left\\n0.5\"]"), std::string::npos) << text;
  EXPECT_NE(text.find("\", style=\"bold\"];"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
  // a root that is also a leaf (depth 0) has one style attribute, not two (audit R)
  PolicyGraphOptions leafOnly;
  leafOnly.maxDepth = 0;
  std::ostringstream root;
  writePolicyGraphDot(m, buildPolicyGraph(m, thresholdPolicy(), m.initialBelief, leafOnly), root);
  EXPECT_NE(root.str().find("\", style=\"bold,dashed\"];"), std::string::npos) << root.str();
  EXPECT_EQ(root.str().find("style", root.str().find("style") + 1), std::string::npos) << root.str();
}

TEST(PolicyGraph, APolicyForAnotherModelIsRefused) {
  const Model m = tiger();
  Policy p;
  p.numStates = 3;
  p.vectors.push_back({Vector::Zero(3), 0, {}});
  EXPECT_THROW(buildPolicyGraph(m, p, m.initialBelief), ModelError);
  EXPECT_THROW(buildPolicyGraph(m, Policy{}, m.initialBelief), ModelError);
  Policy q = thresholdPolicy();
  q.vectors[1].action = 7;
  EXPECT_THROW(buildPolicyGraph(m, q, m.initialBelief), ModelError);
}
