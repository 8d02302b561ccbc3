// The blind-policy solver (Hauskrecht 2000) as an out-of-tree example
// plugin: one alpha vector per action, the value of repeating that action
// forever whatever is observed,
//   alpha_a = R(., a) + gamma * T_a alpha_a,
// found by fixed-point iteration. The max over these vectors is a lower bound
// on the optimal value: the usual initial lower bound of point-based solvers.
#include <semap/plugin/descriptor.hpp>
#include <semap/plugin/solver.hpp>

#include <cmath>

namespace {

class BlindSolver : public semap::Solver {
 public:
  semap::PluginInfo info() const override {
    return {"blind", semap::Category::Solver, "1.0", "blind-policy lower bound (one alpha vector per action)"};
  }
  semap::Capabilities capabilities() const override {
    semap::Capabilities c;
    c.anytime = true;
    return c;
  }
  std::vector<semap::ParamSpec> parameters() const override {
    return {semap::ParamSpec::real("epsilon", 1e-6, 0.0, std::nullopt,
                                   "stop when no alpha vector entry changes by more than this")};
  }

  semap::SolveResult solve(const semap::pomdp::Model& model, const semap::pomdp::Vector& belief,
                           const semap::pomdp::Termination& termination, uint64_t /*seed*/,
                           const ProgressCallback& progress) override {
    semap::pomdp::Stopwatch clock;
    const double epsilon = params().getReal("epsilon");  // every declared parameter is set, defaults filled in
    const int S = model.numStates(), A = model.numActions();
    semap::SolveResult result;
    // start from the worst value so every iterate is a lower bound (anytime)
    std::vector<semap::pomdp::Vector> alpha(A, semap::pomdp::Vector::Constant(S, model.minReward() / (1 - model.discount)));
    result.status = semap::pomdp::SolveStatus::IterationLimit;
    for (int64_t it = 0;; ++it) {
      double change = 0;
      for (int a = 0; a < A; ++a) {
        semap::pomdp::Vector next = model.reward.col(a) + model.discount * (model.transition[a] * alpha[a]);
        change = std::max(change, (next - alpha[a]).cwiseAbs().maxCoeff());
        alpha[a] = std::move(next);
      }
      result.iterations = it + 1;
      if (change <= epsilon) {
        result.status = semap::pomdp::SolveStatus::Converged;
        break;
      }
      if (result.iterations >= termination.maxIterations) break;
      if (clock.seconds() >= termination.timeLimitSeconds) {
        result.status = semap::pomdp::SolveStatus::TimeLimit;
        break;
      }
      if (termination.cancel && termination.cancel->load()) {
        result.status = semap::pomdp::SolveStatus::Cancelled;
        break;
      }
    }
    result.policy.numStates = S;
    for (int a = 0; a < A; ++a) {
      semap::pomdp::AlphaVector v;
      v.values = alpha[a];
      v.action = a;
      result.policy.vectors.push_back(std::move(v));
    }
    result.lowerBound = result.policy.value(belief);
    result.seconds = clock.seconds();
    if (progress) {
      semap::SolveProgress p;
      p.seconds = result.seconds;
      p.iteration = result.iterations;
      p.lowerBound = result.lowerBound;
      p.alphaVectors = result.policy.size();
      progress(p);
    }
    return result;
  }
};

}  // namespace

SEMAP_EXPORT_PLUGIN(BlindSolver, "blind", "solver", "1.0", "blind-policy lower bound (one alpha vector per action)");
