#pragma once
// Perseus (Spaan & Vlassis, JAIR 24, 2005): randomized point-based value
// iteration over a fixed belief set sampled by random exploration.

#include "semap/plugin/solver.hpp"

namespace semap::solvers {

/// The "perseus" solver plugin (see docs/solvers.md).
class PerseusSolver : public Solver {
 public:
  PluginInfo info() const override;
  Capabilities capabilities() const override;
  std::vector<ParamSpec> parameters() const override;
  SolveResult solve(const pomdp::Model& model, const pomdp::Vector& initialBelief,
                    const pomdp::Termination& termination, uint64_t seed,
                    const ProgressCallback& progress = {}) override;
};

}  // namespace semap::solvers
