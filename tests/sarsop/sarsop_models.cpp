#include "sarsop_models.hpp"

#include <random>
#include <vector>

namespace semap::sarsop::testmodels {

namespace {
pomdp::SparseMatrix fromDense(const Eigen::MatrixXd& m) { return m.sparseView(); }
}  // namespace

pomdp::Model tiger() {
  pomdp::Model m;
  m.name = "tiger";
  m.stateNames = {"tiger-left", "tiger-right"};
  m.actionNames = {"listen", "open-left", "open-right"};
  m.observationNames = {"tiger-left", "tiger-right"};
  m.discount = 0.95;
  Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(2, 2), uniform = Eigen::MatrixXd::Constant(2, 2, 0.5);
  Eigen::MatrixXd hear(2, 2);
  hear << 0.85, 0.15, 0.15, 0.85;
  m.transition = {fromDense(identity), fromDense(uniform), fromDense(uniform)};
  m.observation = {fromDense(hear), fromDense(uniform), fromDense(uniform)};
  m.reward.resize(2, 3);
  m.reward << -1, -100, 10, -1, 10, -100;
  m.initialBelief = pomdp::Vector::Constant(2, 0.5);
  return m;
}

pomdp::Model randomModel(uint64_t seed, int S, int A, int O, int fanout) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> pickS(0, S - 1), pickO(0, O - 1);
  auto row = [&](int n, int k) {
    std::vector<double> r(static_cast<size_t>(n), 0.0);
    double total = 0;
    for (int i = 0; i < k; ++i) {
      const int j = std::uniform_int_distribution<int>(0, n - 1)(rng);
      const double w = 0.1 + unit(rng);
      r[static_cast<size_t>(j)] += w;
      total += w;
    }
    for (double& x : r) x /= total;
    return r;
  };
  pomdp::Model m;
  m.name = "random";
  for (int s = 0; s < S; ++s) m.stateNames.push_back("s" + std::to_string(s));
  for (int a = 0; a < A; ++a) m.actionNames.push_back("a" + std::to_string(a));
  for (int o = 0; o < O; ++o) m.observationNames.push_back("o" + std::to_string(o));
  m.discount = 0.95;
  m.reward.resize(S, A);
  for (int a = 0; a < A; ++a) {
    std::vector<Eigen::Triplet<double>> t, ob;
    for (int s = 0; s < S; ++s) {
      const auto r = row(S, fanout);
      for (int j = 0; j < S; ++j)
        if (r[static_cast<size_t>(j)] > 0) t.emplace_back(s, j, r[static_cast<size_t>(j)]);
      const auto q = row(O, fanout);
      for (int o = 0; o < O; ++o)
        if (q[static_cast<size_t>(o)] > 0) ob.emplace_back(s, o, q[static_cast<size_t>(o)]);
      m.reward(s, a) = unit(rng) < 0.2 ? 10.0 * unit(rng) : -unit(rng);
    }
    pomdp::SparseMatrix T(S, S), Ob(S, O);
    T.setFromTriplets(t.begin(), t.end());
    Ob.setFromTriplets(ob.begin(), ob.end());
    m.transition.push_back(T);
    m.observation.push_back(Ob);
  }
  m.initialBelief = pomdp::Vector::Constant(S, 1.0 / S);
  return m;
}

pomdp::Model irRoom(int places, double accuracy, bool wait, double commitReward) {
  const int S = places * places;  // s = a * 3 + b: object A at a, object B at b
  pomdp::Model m;
  m.name = "ir-room";
  for (int a = 0; a < places; ++a)
    for (int b = 0; b < places; ++b) m.stateNames.push_back("A" + std::to_string(a) + "B" + std::to_string(b));
  for (int k = 0; k < places; ++k) m.actionNames.push_back("look" + std::to_string(k));
  m.observationNames = {"none", "A", "B", "AB"};
  m.discount = 0.95;
  m.reward = Eigen::MatrixXd::Constant(S, places, -0.1);
  pomdp::SparseMatrix identity(S, S);
  identity.setIdentity();
  for (int k = 0; k < places; ++k) {
    m.transition.push_back(identity);
    Eigen::MatrixXd ob(S, 4);
    for (int a = 0; a < places; ++a)
      for (int b = 0; b < places; ++b) {
        const double pa = a == k ? accuracy : 1 - accuracy, pb = b == k ? accuracy : 1 - accuracy;  // p("yes")
        const int s = a * places + b;
        ob(s, 0) = (1 - pa) * (1 - pb);
        ob(s, 1) = pa * (1 - pb);
        ob(s, 2) = (1 - pa) * pb;
        ob(s, 3) = pa * pb;
      }
    m.observation.push_back(ob.sparseView());
  }
  if (wait) {
    m.actionNames.push_back("wait");
    m.reward.conservativeResize(Eigen::NoChange, places + 1);
    m.reward.col(places).setZero();
    m.transition.push_back(identity);
    Eigen::MatrixXd ob = Eigen::MatrixXd::Zero(S, 4);
    ob.col(0).setOnes();
    m.observation.push_back(ob.sparseView());
  }
  const double rc = commitReward, ri = 9.0 * commitReward;
  for (int object = 0; object < 2; ++object) {
    pomdp::InformationRewardFactor f;
    f.name = object == 0 ? "commit_A" : "commit_B";
    for (int x = 0; x < places; ++x) {
      f.choiceNames.push_back(f.name + "_" + std::to_string(x));
      pomdp::Vector r(S);
      for (int a = 0; a < places; ++a)
        for (int b = 0; b < places; ++b) r[a * places + b] = ((object == 0 ? a : b) == x) ? rc : -ri;
      f.rewards.push_back(r);
    }
    m.informationRewards.push_back(f);
  }
  m.initialBelief = pomdp::Vector::Constant(S, 1.0 / S);
  return m;
}

pomdp::Model oneSpotRoom(double commitReward) {
  pomdp::Model m;
  m.name = "one-spot";
  m.stateNames = {"here", "none"};
  m.actionNames = {"move_here", "look", "wait"};
  m.observationNames = {"no", "yes"};
  m.discount = 0.95;
  m.reward = Eigen::MatrixXd(2, 3);
  m.reward << -0.1, -0.1, 0, -0.1, -0.1, 0;
  pomdp::SparseMatrix identity(2, 2);
  identity.setIdentity();
  Eigen::MatrixXd blind(2, 2), look(2, 2);
  blind << 1, 0, 1, 0;
  look << 0.1, 0.9, 0.95, 0.05;
  for (int a = 0; a < 3; ++a) {
    m.transition.push_back(identity);
    m.observation.push_back((a == 1 ? look : blind).sparseView());
  }
  pomdp::InformationRewardFactor f;
  f.name = "commit";
  f.choiceNames = {"commit_here", "commit_none"};
  f.rewards = {pomdp::Vector(2), pomdp::Vector(2)};
  f.rewards[0] << commitReward, -9 * commitReward;
  f.rewards[1] << -9 * commitReward, commitReward;
  m.informationRewards.push_back(f);
  m.initialBelief = pomdp::Vector(2);
  m.initialBelief << 1.0 / 3, 2.0 / 3;
  return m;
}

std::string sharedProblem(const std::string& file) { return std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/" + file; }

}  // namespace semap::sarsop::testmodels
