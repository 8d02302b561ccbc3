#pragma once
// A model for the plugin tests: two states, one action, reward 1, so any
// vector is the solver's choice.

#include "semap/pomdp/model.hpp"

namespace semap::test {

inline pomdp::Model twoStateModel() {
  pomdp::Model m;
  m.stateNames = {"a", "b"};
  m.actionNames = {"stay"};
  m.observationNames = {"o"};
  pomdp::SparseMatrix t(2, 2), o(2, 1);
  t.insert(0, 0) = 1;
  t.insert(1, 1) = 1;
  o.insert(0, 0) = 1;
  o.insert(1, 0) = 1;
  m.transition = {t};
  m.observation = {o};
  m.reward = Eigen::MatrixXd::Constant(2, 1, 1.0);
  m.discount = 0.5;
  m.initialBelief = pomdp::Vector::Constant(2, 0.5);
  return m;
}

}  // namespace semap::test
