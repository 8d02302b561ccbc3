#pragma once
/// @file The Solver category: anytime point-based POMDP solvers.

#include <functional>
#include <optional>

#include "semap/plugin/plugin.hpp"
#include "semap/pomdp/model.hpp"
#include "semap/pomdp/policy.hpp"
#include "semap/pomdp/termination.hpp"

namespace semap {

/// Progress reported during a solve (for terminals and traces).
struct SolveProgress {
  double seconds = 0;
  int64_t iteration = 0;
  double lowerBound = 0;
  std::optional<double> upperBound;
  size_t alphaVectors = 0;
  size_t beliefs = 0;
};

/// What a solve produced. The policy is a kernel value type: nothing in it
/// points into plugin code.
struct SolveResult {
  pomdp::SolveStatus status = pomdp::SolveStatus::Failed;
  pomdp::Policy policy;
  double lowerBound = 0;             ///< value of the policy at the initial belief
  std::optional<double> upperBound;  ///< if capabilities().upperBound
  double seconds = 0;
  int64_t iterations = 0;
  std::string message;               ///< why it failed, or a note
};

/// The solver plugin category (see docs/plugin-guide.md).
class SEMAP_VISIBLE Solver : public Plugin {
 public:
  /// Defined in libsemap (the key function).
  ~Solver() override;
  using ProgressCallback = std::function<void(const SolveProgress&)>;

  /// Solves `model` from `initialBelief` until `termination` says stop.
  /// Must be anytime: on a time limit the best policy so far is returned.
  /// Seeded from `seed` where the algorithm samples.
  virtual SolveResult solve(const pomdp::Model& model, const pomdp::Vector& initialBelief,
                            const pomdp::Termination& termination, uint64_t seed,
                            const ProgressCallback& progress = {}) = 0;
};

/// What a solver returns when its limit (the time limit, the cancel flag that
/// Ctrl-C and --memory raise) stopped it in its set-up, before it had a value
/// function of its own: e.g. a BackupContext built with a stop test that threw
/// semap::Interrupted on a model of millions of states. The policy is the
/// single vector min R / (1 - gamma) (a lower bound whatever the model), its
/// value at `initialBelief` the lower bound, the message says where it
/// stopped (`during`, e.g. "building the backup tables"); the status says why.
SolveResult stoppedDuringSetUp(const pomdp::Model& model, const pomdp::Vector& initialBelief, pomdp::SolveStatus status,
                               double seconds, const std::string& during);

}  // namespace semap
