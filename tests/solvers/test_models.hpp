#pragma once
// Small POMDPs built in code for the solver tests and the benchmark: Tiger
// (Kaelbling, Littman & Cassandra 1998) and a POMDP-IR "room" (a robot moving
// between waypoints and looking for objects, one IR factor per object).

#include <cmath>
#include <string>
#include <vector>

#include "semap/pomdp/model.hpp"

namespace semap::testing {

inline pomdp::SparseMatrix denseToSparse(const Eigen::MatrixXd& m) { return m.sparseView(); }

/// tiger.95: listen (-1, 85% accurate), open-left/open-right (+10 / -100), gamma 0.95.
inline pomdp::Model tigerModel() {
  pomdp::Model m;
  m.name = "tiger";
  m.stateNames = {"tiger-left", "tiger-right"};
  m.actionNames = {"listen", "open-left", "open-right"};
  m.observationNames = {"tiger-left", "tiger-right"};
  Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd uniform = Eigen::MatrixXd::Constant(2, 2, 0.5);
  Eigen::MatrixXd listen(2, 2);
  listen << 0.85, 0.15, 0.15, 0.85;
  m.transition = {denseToSparse(identity), denseToSparse(uniform), denseToSparse(uniform)};
  m.observation = {denseToSparse(listen), denseToSparse(uniform), denseToSparse(uniform)};
  m.reward.resize(2, 3);
  m.reward << -1, -100, 10,  //
      -1, 10, -100;
  m.discount = 0.95;
  m.initialBelief = Eigen::Vector2d(0.5, 0.5);
  return m;
}

/// A model of `states` states whose tables take a solver's set-up long to
/// build (a few hundred ms for 400 000): two actions that leave the state as it
/// is, "stay" earning 1 and "idle" 0, and two observations of probability 1/2
/// each. V*(b) = 1 / (1 - gamma) = 20; min R / (1 - gamma) = 0.
inline pomdp::Model largeIdleModel(int states) {
  pomdp::Model m;
  m.name = "large-idle";
  for (int s = 0; s < states; ++s) m.stateNames.push_back("s" + std::to_string(s));
  m.actionNames = {"stay", "idle"};
  m.observationNames = {"heads", "tails"};
  pomdp::SparseMatrix identity(states, states);
  identity.setIdentity();
  pomdp::SparseMatrix coin(states, 2);
  std::vector<Eigen::Triplet<double>> halves;
  for (int s = 0; s < states; ++s) {
    halves.emplace_back(s, 0, 0.5);
    halves.emplace_back(s, 1, 0.5);
  }
  coin.setFromTriplets(halves.begin(), halves.end());
  m.transition = {identity, identity};
  m.observation = {coin, coin};
  m.reward = Eigen::MatrixXd::Zero(states, 2);
  m.reward.col(0).setOnes();
  m.discount = 0.95;
  m.initialBelief = pomdp::Vector::Constant(states, 1.0 / states);
  return m;
}

/// A room: `waypoints` places the robot moves between (deterministically, cost
/// `moveCost`), and `objects` objects each at one waypoint or "none". "look"
/// (cost `lookCost`) reports per object "yes" with 0.8 when it is at the robot's
/// waypoint and 0.2 otherwise. Each object has an IR factor with one commit
/// choice per value: +rc when right, -ri when wrong (beta = ri/(rc+ri)).
/// With `wait`, a last action "wait" that costs nothing and changes nothing
/// (the compiled partitions' doNothing: T = I, one certain observation).
/// Joint state: robot, then the objects (first most significant).
inline pomdp::Model roomModel(int waypoints, int objects, double rc = 1.0, double ri = 9.0, double moveCost = 0.1,
                              double lookCost = 0.05, double discount = 0.95, bool wait = false) {
  pomdp::Model m;
  m.name = "room" + std::to_string(waypoints) + "x" + std::to_string(objects);
  const int values = waypoints + 1;  // last value = none
  int combos = 1;
  for (int k = 0; k < objects; ++k) combos *= values;
  const int S = waypoints * combos;
  auto robotOf = [&](int s) { return s / combos; };
  auto objectOf = [&](int s, int k) {
    int rest = s % combos;
    for (int j = objects - 1; j > k; --j) rest /= values;
    return rest % values;
  };
  for (int s = 0; s < S; ++s) {
    std::string name = "r" + std::to_string(robotOf(s));
    for (int k = 0; k < objects; ++k) name += "_o" + std::to_string(k) + "=" + std::to_string(objectOf(s, k));
    m.stateNames.push_back(name);
  }
  for (int w = 0; w < waypoints; ++w) m.actionNames.push_back("move_w" + std::to_string(w));
  m.actionNames.push_back("look");
  if (wait) m.actionNames.push_back("wait");
  const int O = 1 << objects;
  for (int o = 0; o < O; ++o) {
    std::string name;
    for (int k = 0; k < objects; ++k) name += ((o >> k) & 1) ? "y" : "n";
    m.observationNames.push_back(name);
  }
  const int A = waypoints + 1 + (wait ? 1 : 0);
  m.reward = Eigen::MatrixXd::Zero(S, A);
  for (int a = 0; a < A; ++a) {
    std::vector<Eigen::Triplet<double>> t, ob;
    for (int s = 0; s < S; ++s) {
      if (a < waypoints) {
        const int next = a * combos + s % combos;
        t.emplace_back(s, next, 1.0);
        ob.emplace_back(s, 0, 1.0);  // moving observes nothing
        m.reward(s, a) = -moveCost;
      } else if (a > waypoints) {  // wait
        t.emplace_back(s, s, 1.0);
        ob.emplace_back(s, 0, 1.0);
      } else {
        t.emplace_back(s, s, 1.0);
        m.reward(s, a) = -lookCost;
        // observation after looking, from the next state s (= s)
        for (int o = 0; o < O; ++o) {
          double p = 1.0;
          for (int k = 0; k < objects; ++k) {
            const bool here = objectOf(s, k) == robotOf(s);
            const double yes = here ? 0.8 : 0.2;
            p *= ((o >> k) & 1) ? yes : 1.0 - yes;
          }
          ob.emplace_back(s, o, p);
        }
      }
    }
    pomdp::SparseMatrix T(S, S), Ob(S, O);
    T.setFromTriplets(t.begin(), t.end());
    Ob.setFromTriplets(ob.begin(), ob.end());
    m.transition.push_back(T);
    m.observation.push_back(Ob);
  }
  for (int k = 0; k < objects; ++k) {
    pomdp::InformationRewardFactor f;
    f.name = "commit_o" + std::to_string(k);
    for (int v = 0; v < values; ++v) {
      f.choiceNames.push_back(v < waypoints ? "at_w" + std::to_string(v) : "none");
      pomdp::Vector r(S);
      for (int s = 0; s < S; ++s) r[s] = objectOf(s, k) == v ? rc : -ri;
      f.rewards.push_back(r);
    }
    m.informationRewards.push_back(f);
  }
  m.discount = discount;
  m.initialBelief = pomdp::Vector::Zero(S);
  for (int s = 0; s < combos; ++s) m.initialBelief[s] = 1.0 / combos;  // robot at w0, objects uniform
  return m;
}

}  // namespace semap::testing
