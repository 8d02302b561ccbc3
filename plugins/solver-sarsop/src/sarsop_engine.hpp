#pragma once
// SARSOP (Kurniawati, Hsu & Lee, RSS 2008): successive approximations of the
// reachable space under optimal policies. The engine holds the belief tree,
// both bounds and the deep-sampling bins; its parts live in one file each:
//   sarsop_engine.cpp  set-up, node expansion, the backup, the main loop
//   sampling.cpp       trials guided by the upper bound and the gap, SDS bins
//   pruning.cpp        dominated vectors and sub-optimal action branches
// The engine has no randomness: trials break ties by the lowest index, so a
// solve is a function of the model, the start belief and the limits (the time
// limit decides where an unconverged run stops).

#include <cstdint>
#include <functional>
#include <vector>

#include "belief_tree.hpp"
#include "lower_bound.hpp"
#include "sampling.hpp"
#include "upper_bound.hpp"
#include "semap/plugin/solver.hpp"
#include "semap/pomdp/backup.hpp"
#include "semap/pomdp/termination.hpp"

namespace semap::sarsop {

/// The tunable parts of the algorithm (the plugin's declared parameters).
struct SarsopOptions {
  double kappa = 0.5;           ///< trial improvement factor: a trial aims to cut the root gap by this fraction
  double delta = 0.1;           ///< delta-dominance: neighbourhood (L1) of the tree's beliefs a vector must win in
  double pruneGrowth = 0.1;     ///< prune when |Gamma| grew by this fraction since the last prune
  int sdsBins = 5;              ///< selective deep sampling bins per dimension (0 = off)
  double fibTolerance = 1e-7;   ///< stop the FIB iteration when no Q changes by more
  double fibTimeFraction = 0.2; ///< at most this share of the time limit for the FIB
  int maxDepth = 0;             ///< trial depth limit (0 = where gamma^t (Vmax - Vmin) < 1e-6 precision)
  double progressInterval = 0.5;///< seconds between progress reports
  bool parallel = true;         ///< expand nodes and refresh beliefs through semap::parallel
};

/// Counters for reports and tests.
struct SarsopStatistics {
  int64_t trials = 0;
  int64_t backups = 0;
  int64_t prunes = 0;
  int64_t prunedVectors = 0;
  int64_t prunedBranches = 0;
  int64_t deepSamples = 0;  ///< trial steps taken only because SDS predicted a gain
  int maxTrialDepth = 0;
  FibReport fib;
  double setupSeconds = 0;         ///< blind policies, FIB, root expansion
  double longestTrialSeconds = 0;  ///< one trial with its backups
  double longestPruneSeconds = 0;
};

/// One SARSOP solve of one model.
class SarsopEngine {
 public:
  /// The model must outlive the engine. Throws ModelError on an inconsistent
  /// model, and semap::Interrupted when `stop` answers true while the backup
  /// tables are built (a very large model under a limit).
  SarsopEngine(const pomdp::Model& model, SarsopOptions options, const std::function<bool()>& stop = {});

  /// Runs until the gap at b0 is at most termination.precision, or a limit;
  /// the set-up (blind policies, fast informed bound) heeds the limits too.
  SolveResult solve(const pomdp::Vector& initialBelief, const pomdp::Termination& termination,
                    const Solver::ProgressCallback& progress = {});

  const LowerBound& lower() const { return lower_; }
  const UpperBound& upper() const { return upper_; }
  const BeliefTree& tree() const { return tree_; }
  const SarsopStatistics& statistics() const { return stats_; }
  /// Bounds at the root (after solve).
  double rootLower() { return refreshLower(root_); }
  double rootUpper() { return refreshUpper(root_); }
  /// The sawtooth upper bound at any belief (for tests).
  double upperAt(const SparseBelief& b) const;
  /// The lower bound at any belief (for tests).
  double lowerAt(const SparseBelief& b) const;

 private:
  // --- sarsop_engine.cpp
  void initialise(const pomdp::Vector& initialBelief, const pomdp::Stopwatch& clock,
                  const pomdp::Termination& termination);
  /// The bounds and IR choices of a new node; the lower bound only if
  /// `withLower` (else left to a batched lowerBatch()).
  void initialiseNode(int node, bool withLower = true);
  /// Brings the lower-bound caches of `nodes` up to date, reading Gamma once
  /// per batch of beliefs (LowerBound's batched evaluate); in parallel over
  /// batches when `parallel`. The same values as node-by-node evaluation.
  /// Deep-sampling bins are left to the caller.
  void lowerBatch(const std::vector<int>& nodes, bool parallel);
  double refreshLower(int node);
  double refreshUpper(int node);
  void expand(int node);
  /// Bounds of every branch from the children's refreshed bounds.
  void updateBranches(int node);
  /// Alpha-vector backup and upper-bound update at an expanded node.
  void backup(int node);
  bool useParallel(size_t work) const;
  /// The branch's only successor is the node itself: the action leaves this
  /// belief as it is and observes one observation for certain.
  bool selfLoop(int node, const ActionBranch& br) const;
  /// A self-loop of a stationary action: "repeat it forever" is a real
  /// policy from every state, so the lower bound may use it too.
  bool waitsForever(int node, int action) const;
  // --- sampling.cpp
  /// One trial from the root; backs up the sampled path leaf to root.
  void trial(const pomdp::Stopwatch& clock, double timeLimit);
  // --- pruning.cpp
  void prune(const pomdp::Stopwatch& clock, double timeLimit);
  void compactUpperBound();

  const pomdp::Model& model_;
  SarsopOptions options_;
  pomdp::BackupContext context_;
  LowerBound lower_;
  UpperBound upper_;
  BeliefTree tree_;
  DeepSamplingBins bins_;
  SarsopStatistics stats_;
  int root_ = -1;
  int maxDepth_ = 1000;
  size_t sizeAtLastPrune_ = 0;
  double valueMin_ = 0, valueMax_ = 0;
  std::vector<int> path_;
  /// Per action: T_a is the identity and one observation is certain after it
  /// from every state, so "repeat a forever" is worth (R_a + IR)/(1 - g)
  /// from every state (a waiting action such as POMDP-IR's doNothing).
  std::vector<char> stationary_;
};

}  // namespace semap::sarsop
