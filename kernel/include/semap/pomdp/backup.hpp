#pragma once
/// @file Shared point-based machinery for alpha-vector solvers (PBVI, Perseus,
/// SARSOP): per-model precomputation, the point-based Bellman backup with the
/// factored information-reward (POMDP-IR) term, belief successors, sampling,
/// pruning and lower-bound initialisers.
///
/// The backup at a belief b never enumerates the product of IR choices: each
/// IR factor's best commit choice (or null) is taken independently at b and its
/// reward vector is added to the backed-up vector, which costs |A_d| backups
/// plus sum_i |A_IR,i| dot products.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include "semap/core/seeder.hpp"
#include "semap/pomdp/model.hpp"
#include "semap/pomdp/policy.hpp"
#include "semap/pomdp/termination.hpp"

namespace semap::pomdp {

/// A belief's support: the states of non-zero mass, in increasing order, and their mass.
struct SparseBelief {
  std::vector<int> index;     ///< states with mass > 0, increasing
  std::vector<double> mass;   ///< their probabilities

  SparseBelief() = default;
  /// The support of the dense belief `b` (entries <= 0 are dropped).
  explicit SparseBelief(const Vector& b) { assign(b); }
  /// Replaces the contents with the support of `b`, reusing storage.
  void assign(const Vector& b);
  /// sum_s b(s) v(s).
  double dot(const Vector& v) const;
  /// Number of states in the support.
  size_t size() const { return index.size(); }
  /// The dense belief over `numStates` states.
  Vector dense(int numStates) const;
};

/// Per-model data that makes backups fast. Holds a pointer to the model: the
/// model must outlive the context.
class BackupContext {
 public:
  /// Precomputes M_ao(s,s') = T(s,s'|a) O(o|s',a) for every action a and
  /// observation o, the observations possible after each action, the reward
  /// columns and the IR reward vectors. Throws ModelError on inconsistent sizes.
  explicit BackupContext(const Model& model);
  /// The same, asking `stop` before each action's tables and every few
  /// thousand states: when it answers true the construction ends with
  /// semap::Interrupted (a solver's set-up on a very large model under a time
  /// limit or a cancel flag; the solver then returns minRewardPolicy()).
  BackupContext(const Model& model, const std::function<bool()>& stop);

  /// The model the context was built from.
  const Model& model() const { return *model_; }
  /// |S|.
  int numStates() const { return numStates_; }
  /// |A_d|, the number of domain actions.
  int numActions() const { return numActions_; }
  /// |O|.
  int numObservations() const { return numObservations_; }
  /// The discount gamma.
  double discount() const { return model_->discount; }

  /// M_ao (|S| x |S|, row-major): (M_ao alpha)(s) = sum_s' T(s,s'|a) O(o|s',a) alpha(s').
  const SparseMatrix& projection(int action, int observation) const {
    return projection_[static_cast<size_t>(action) * numObservations_ + observation];
  }
  /// Observations o with O(o|s',a) > 0 for some s' (increasing).
  const std::vector<int>& possibleObservations(int action) const { return possible_[action]; }
  /// R(., a), the domain reward of action a, as a dense vector.
  const Vector& reward(int action) const { return reward_[action]; }
  /// True when the model has information-reward factors.
  bool hasInformationRewards() const { return !model_->informationRewards.empty(); }
  /// T_a (row-major, rows are s): the model's transition matrix of action a.
  const SparseMatrix& transition(int action) const { return model_->transition[action]; }
  /// O_a (row-major, rows are s'): the model's observation matrix of action a.
  const SparseMatrix& observation(int action) const { return model_->observation[action]; }
  /// min over (s,a) of the domain reward R(s,a) (IR choices null, worth 0).
  double minDomainReward() const { return minDomainReward_; }
  /// max over (s,a) of R(s,a) plus, per IR factor, max(0, max_c r_c(s)).
  double maxReward() const { return maxReward_; }

 private:
  const Model* model_;
  int numStates_ = 0;
  int numActions_ = 0;
  int numObservations_ = 0;
  std::vector<SparseMatrix> projection_;
  std::vector<std::vector<int>> possible_;
  std::vector<Vector> reward_;
  double minDomainReward_ = 0;
  double maxReward_ = 0;
};

/// The alpha vectors of a value function packed into one |S| x |Gamma|
/// row-major matrix, so that the values of all vectors at a sparse belief are
/// one contiguous, vectorised pass over the belief's support.
class AlphaMatrix {
 public:
  AlphaMatrix() = default;
  /// Packs `vectors` (all of the same size).
  explicit AlphaMatrix(const std::vector<AlphaVector>& vectors) { assign(vectors); }
  /// Replaces the contents with `vectors`, reusing storage.
  void assign(const std::vector<AlphaVector>& vectors);
  /// Adds one vector after the others (amortised O(|S|): the storage grows
  /// by doubling); throws Error (a misuse) when its size differs from the others'.
  void append(const Vector& alpha);
  /// Number of vectors.
  size_t size() const { return count_; }
  /// True when there are no vectors.
  bool empty() const { return size() == 0; }
  /// Index of the vector maximal at b (lowest index on ties), its value in
  /// `value` when given; throws Error (a misuse) when empty.
  size_t argmax(const SparseBelief& b, double* value = nullptr) const;
  /// Vector j's value in state s.
  double at(int s, size_t j) const { return values_(s, static_cast<Eigen::Index>(j)); }
  using Storage = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  /// The packed values: row s, column j = alpha_j(s) (|S| x size()).
  Eigen::Block<const Storage> values() const { return values_.leftCols(static_cast<Eigen::Index>(count_)); }

 private:
  Storage values_;   // |S| x capacity; the first count_ columns are in use
  size_t count_ = 0;
};

/// Index of the vector of `gamma` maximal at b (lowest index on ties); throws
/// Error (a misuse) when gamma is empty.
size_t bestVector(const std::vector<AlphaVector>& gamma, const SparseBelief& b, double* value = nullptr);
/// max_{alpha in gamma} alpha.b; throws Error (a misuse) when gamma is empty.
double valueAt(const std::vector<AlphaVector>& gamma, const Vector& b);

/// Point-based Bellman backup at b: for each domain action a,
/// alpha_a = R(.,a) + IR(b) + gamma sum_o M_ao alpha*_ao with alpha*_ao the
/// vector of `gamma` maximal at b_ao = M_ao^T b, and IR(b) the reward vectors
/// of each IR factor's best choice at b (null when every commit is negative).
/// Returns the alpha_a maximal at b with its action and IR choices; its value
/// at b in `value` when given. Throws Error (a misuse) when `gamma` is empty.
AlphaVector backup(const BackupContext& context, const std::vector<AlphaVector>& gamma, const Vector& b,
                   double* value = nullptr);
/// The same backup against a packed value function (faster for large Gamma).
AlphaVector backup(const BackupContext& context, const AlphaMatrix& gamma, const SparseBelief& b,
                   double* value = nullptr);

/// Backs up every belief against the same value function, in parallel through
/// semap::parallel::forEach (the serial path gives the same result). The i-th
/// result belongs to beliefs[i]; values[i] is its value at beliefs[i] when given.
std::vector<AlphaVector> backupAll(const BackupContext& context, const AlphaMatrix& gamma,
                                   const std::vector<SparseBelief>& beliefs, std::vector<double>* values = nullptr);
/// V(b) for every belief (parallel, same result serially); throws Error (a misuse) when gamma is empty.
std::vector<double> valuesAt(const AlphaMatrix& gamma, const std::vector<SparseBelief>& beliefs);

/// The best IR choice per factor at b (-1 = null) and the total IR value at b.
double bestInformationChoices(const BackupContext& context, const SparseBelief& b, std::vector<int>& choices);

/// One successor belief of a belief under an action.
struct BeliefSuccessor {
  int observation = 0;       ///< o
  double probability = 0;    ///< p(o | b, a) > 0
  SparseBelief belief;       ///< b_ao, normalised
};
/// Every successor of b under `action` with p(o|b,a) > `minProbability`, by increasing o.
std::vector<BeliefSuccessor> successors(const BackupContext& context, const SparseBelief& b, int action,
                                        double minProbability = 0.0);
/// p(o | b, a).
double observationProbability(const BackupContext& context, const SparseBelief& b, int action, int observation);
/// Writes the normalised b_ao into `out` and returns p(o|b,a); returns 0 and
/// leaves `out` empty when the observation is impossible.
double updateBelief(const BackupContext& context, const SparseBelief& b, int action, int observation,
                    SparseBelief& out);

/// s ~ b.
int sampleState(const SparseBelief& b, Rng& rng);
/// s' ~ T(s, . | a).
int sampleNextState(const BackupContext& context, int state, int action, Rng& rng);
/// o ~ O(. | s', a).
int sampleObservation(const BackupContext& context, int nextState, int action, Rng& rng);
/// sum_s |a(s) - b(s)| of two sparse beliefs.
double l1Distance(const SparseBelief& a, const SparseBelief& b);

/// Removes vectors pointwise dominated by another (alpha <= beta + epsilon in
/// every state); of equal vectors the first is kept. Order is otherwise kept.
void prunePointwiseDominated(std::vector<AlphaVector>& gamma, double epsilon = 1e-12);

/// The blind-policy lower bound: for each domain action a, the value of
/// executing a forever, alpha_a = R(.,a) + gamma T_a alpha_a, iterated until
/// the largest change is below `tolerance` (IR choices null). One vector per action.
std::vector<AlphaVector> blindPolicyVectors(const BackupContext& context, double tolerance = 1e-8,
                                            int maxIterations = 100000);
/// The same, ending the iteration early when `stop` answers true (asked
/// before each iteration): each iterate is a lower bound, since the
/// iteration starts from min R(.,a) / (1 - gamma), so an early end is safe.
std::vector<AlphaVector> blindPolicyVectors(const BackupContext& context, double tolerance, int maxIterations,
                                            const std::function<bool()>& stop);
/// The single vector min_{s,a} R(s,a) / (1 - gamma) of Perseus (IR choices null).
AlphaVector minRewardVector(const BackupContext& context);
/// The same from the model alone (no BackupContext needed): a solver stopped
/// before its set-up ended returns this as its policy.
AlphaVector minRewardVector(const Model& model);

// ---- utilities shared by the point-based solver plugins ----------------------

/// Removes exact duplicates (same action, IR choices and values); the first copy is kept.
void removeDuplicateVectors(std::vector<AlphaVector>& gamma);

/// Beliefs reached by random-action trajectories from b0: each trajectory
/// restarts at b0 after `depth` steps (or at an impossible step); b0 comes
/// first and beliefs equal (within 1e-9 in L1) to one already kept are
/// skipped. Stops at `count` beliefs, after 50*count steps without enough
/// distinct beliefs, after 10 000 steps in a row that find none new (the
/// reachable set is found), or when `stop` returns true (checked every 64
/// steps).
std::vector<SparseBelief> exploreBeliefs(const BackupContext& context, const SparseBelief& b0, size_t count,
                                         int depth, Rng& rng, const std::function<bool()>& stop = {});
/// The same, also stopping, once it holds `minCount` beliefs, before their
/// supports would add up to more than `maxSupport` states (`supportLimited`,
/// when given, says whether that is why it stopped). The beliefs it returns
/// are the first ones the plain form returns, in the same order.
std::vector<SparseBelief> exploreBeliefs(const BackupContext& context, const SparseBelief& b0, size_t count, int depth,
                                         Rng& rng, const std::function<bool()>& stop, size_t maxSupport,
                                         size_t minCount, bool* supportLimited = nullptr);

/// A set of distinct beliefs: insertions equal (after rounding to 1e-10) to
/// a member are refused. Keeps insertion order.
class BeliefSet {
 public:
  /// Adds b unless it is already there; true when added.
  bool insert(const SparseBelief& b);
  /// The members, in insertion order.
  const std::vector<SparseBelief>& beliefs() const { return beliefs_; }
  /// Number of members.
  size_t size() const { return beliefs_.size(); }

 private:
  std::vector<SparseBelief> beliefs_;
  std::unordered_multimap<uint64_t, size_t> index_;
};

/// How the solvers' runs of their greedy policy from b0 go.
struct GreedyRuns {
  int trajectories = 0;  ///< number of runs
  int depth = 0;         ///< steps per run, at most
  /// In a model with IR factors, where the best vector's action is a wait
  /// that commits to nothing (it leaves the belief as it is, b_ao = b for
  /// the sampled o, and every IR choice is null), take another action
  /// instead: with probability 1/2 the best by one step of lookahead of
  /// those that can change the belief, otherwise one drawn at random.
  /// Waiting forever is all such a vector promises, and a run that waits
  /// only revisits its belief: a policy that still idles everywhere (a free
  /// doNothing before any look has paid) would never leave b0. The beliefs
  /// after the first such step are not the policy's: they are backed up but
  /// not reported as visited.
  bool pastWaits = false;
};

/// The beliefs visited by `runs.trajectories` runs of the greedy policy of
/// `vectors` (packed in `gamma`) from b0, each of at most `runs.depth` steps with
/// states, observations sampled from the model (reaching beliefs the policy
/// actually meets, so that backing them up keeps execution consistent with
/// the bound). In visiting order, b0 excluded; may repeat beliefs. With
/// runs.pastWaits a run ends at its first step past a wait.
std::vector<SparseBelief> greedyTrajectoryBeliefs(const BackupContext& context, const AlphaMatrix& gamma,
                                                  const std::vector<AlphaVector>& vectors, const SparseBelief& b0,
                                                  const GreedyRuns& runs, Rng& rng);

/// Runs of the greedy policy of `vectors` (packed in `gamma`) from b0 (as
/// `runs` says), with states and observations sampled from the
/// model, whose beliefs are then backed up from the last one back to b0, each
/// against the vectors as they stand (so a belief's backup already sees the
/// vector just found at its successor). A backed-up vector joins `vectors`
/// (and `gamma`) only when it raises the value at its belief, so no value
/// anywhere decreases. Runs are sequential (each starts from the vectors the
/// previous one left) and draw only from `rng`. `stop` is checked before each
/// backup. Returns the number of vectors added; the beliefs the policy
/// visited (b0 excluded, in visiting order, up to a run's first step past a
/// wait) are appended to `visited` when given.
size_t backUpGreedyTrajectories(const BackupContext& context, std::vector<AlphaVector>& vectors, AlphaMatrix& gamma,
                                const SparseBelief& b0, const GreedyRuns& runs, Rng& rng,
                                std::vector<SparseBelief>* visited = nullptr, const std::function<bool()>& stop = {});

/// The 0.1 signatures, kept so that plugins built against them still load:
/// `{trajectories, depth}` with pastWaits off, as before.
[[deprecated("pass a pomdp::GreedyRuns")]] std::vector<SparseBelief> greedyTrajectoryBeliefs(
    const BackupContext& context, const AlphaMatrix& gamma, const std::vector<AlphaVector>& vectors,
    const SparseBelief& b0, int trajectories, int depth, Rng& rng);
[[deprecated("pass a pomdp::GreedyRuns")]] size_t backUpGreedyTrajectories(const BackupContext& context,
                                                                           std::vector<AlphaVector>& vectors,
                                                                           AlphaMatrix& gamma, const SparseBelief& b0,
                                                                           int trajectories, int depth, Rng& rng,
                                                                           std::vector<SparseBelief>* visited = nullptr,
                                                                           const std::function<bool()>& stop = {});

/// Watches a pomdp::Termination: time, iterations and the cancel flag.
class TerminationWatch {
 public:
  /// Starts the clock now.
  explicit TerminationWatch(const Termination& termination) : termination_(termination) {}
  /// Seconds since construction.
  double seconds() const { return clock_.seconds(); }
  /// The reason to stop after `iterations` completed iterations, if any
  /// (Cancelled, TimeLimit or IterationLimit, in that order).
  std::optional<SolveStatus> reason(int64_t iterations) const;
  /// True when the cancel flag is set or the time is up (checked inside iterations).
  bool interrupted() const;
  /// Why interrupted() is true: Cancelled when the cancel flag is set, else TimeLimit.
  SolveStatus interruption() const;
  /// The termination being watched.
  const Termination& termination() const { return termination_; }

 private:
  Termination termination_;
  Stopwatch clock_;
};

/// The backup tables of `model`, built while `watch` is not interrupted():
/// null when the time ran out or the cancel flag was set first (a model of
/// millions of states), and the solver should return stoppedDuringSetUp().
std::unique_ptr<const BackupContext> buildBackupContext(const Model& model, const TerminationWatch& watch);

}  // namespace semap::pomdp
