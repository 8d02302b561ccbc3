#pragma once
// PBVI (Pineau, Gordon & Thrun, IJCAI 2003): point-based value iteration over
// a belief set grown by stochastic simulation with exploratory actions.

#include "semap/plugin/solver.hpp"

namespace semap::solvers {

/// The "pbvi" solver plugin (see docs/solvers.md).
class PbviSolver : public Solver {
 public:
  PluginInfo info() const override;
  Capabilities capabilities() const override;
  std::vector<ParamSpec> parameters() const override;
  SolveResult solve(const pomdp::Model& model, const pomdp::Vector& initialBelief,
                    const pomdp::Termination& termination, uint64_t seed,
                    const ProgressCallback& progress = {}) override;
};

}  // namespace semap::solvers
