// Utilities shared by the point-based solver plugins: de-duplication of
// vectors, belief sampling by random exploration, and termination checks.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <unordered_map>

#include "semap/core/error.hpp"
#include "semap/pomdp/backup.hpp"

namespace semap::pomdp {

namespace {

constexpr double kSameBelief = 1e-12;  // L1 distance under which a successor is its own belief

uint64_t hashCombine(uint64_t h, uint64_t v) { return splitmix64(h ^ (v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2))); }

uint64_t hashVector(const AlphaVector& alpha) {
  uint64_t h = static_cast<uint64_t>(alpha.action) + 1;
  for (int c : alpha.irChoices) h = hashCombine(h, static_cast<uint64_t>(c + 2));
  for (Eigen::Index s = 0; s < alpha.values.size(); ++s) {
    double v = alpha.values[s];
    if (v == 0) v = 0;  // -0 == +0
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = hashCombine(h, bits);
  }
  return h;
}

bool sameVector(const AlphaVector& a, const AlphaVector& b) {
  return a.action == b.action && a.irChoices == b.irChoices && a.values.size() == b.values.size() &&
         a.values == b.values;
}

// Beliefs equal after rounding to 1e-10 share a key.
uint64_t hashBelief(const SparseBelief& b) {
  uint64_t h = 0x51ed270b27bd8fa1ULL;
  for (size_t k = 0; k < b.size(); ++k) {
    h = hashCombine(h, static_cast<uint64_t>(b.index[k]));
    h = hashCombine(h, static_cast<uint64_t>(std::llround(b.mass[k] * 1e10)));
  }
  return h;
}

// The best action at b by one step of lookahead on `gamma`, R(b,a) + gamma
// sum_o p(o|b,a) max_alpha alpha.b_ao, among those with a successor other
// than b itself; -1 when none has. (IR rewards do not depend on the domain
// action, so they leave the choice unchanged.)
int bestChangingAction(const BackupContext& context, const AlphaMatrix& gamma, const SparseBelief& b) {
  double bestQ = -std::numeric_limits<double>::infinity();
  int best = -1;
  for (int a = 0; a < context.numActions(); ++a) {
    bool changes = false;
    double q = b.dot(context.reward(a));
    for (const BeliefSuccessor& next : successors(context, b, a)) {
      changes = changes || !(l1Distance(next.belief, b) < kSameBelief);
      double v = 0;
      gamma.argmax(next.belief, &v);
      q += context.discount() * next.probability * v;
    }
    if (changes && q > bestQ) {
      bestQ = q;
      best = a;
    }
  }
  return best;
}

enum class Step { Impossible, Followed, SteppedPast };

// One step of a greedy run from b in `state`: the best vector's action, or,
// with runs.pastWaits in a model with IR factors, where that is a wait that
// commits to nothing (b_ao = b for the sampled o, every IR choice null),
// another action: with probability 1/2 the best by one step of lookahead of
// those that can change b, otherwise one drawn at random. Writes the
// successor into `next` and advances `state`.
Step greedyStep(const BackupContext& context, const AlphaMatrix& gamma, const std::vector<AlphaVector>& vectors,
                const GreedyRuns& runs, const SparseBelief& b, int& state, Rng& rng, SparseBelief& next) {
  auto step = [&](int a) {
    const int nextState = sampleNextState(context, state, a, rng);
    const int o = sampleObservation(context, nextState, a, rng);
    if (updateBelief(context, b, a, o, next) <= 0) return false;
    state = nextState;
    return true;
  };
  const AlphaVector& best = vectors[gamma.argmax(b)];
  const int before = state;
  if (!step(best.action)) return Step::Impossible;
  if (!runs.pastWaits || !context.hasInformationRewards() || context.numActions() < 2 ||
      !(l1Distance(next, b) < kSameBelief))
    return Step::Followed;
  // a wait that commits to a value is the policy's own plan: keep it
  if (std::any_of(best.irChoices.begin(), best.irChoices.end(), [](int c) { return c >= 0; })) return Step::Followed;
  // the lookahead alone keeps to the cheapest look (the vectors know nothing
  // yet); random actions alone rarely chain enough looks in a large room
  int other = -1;
  if (std::bernoulli_distribution(0.5)(rng)) other = bestChangingAction(context, gamma, b);
  if (other < 0) {
    other = std::uniform_int_distribution<int>(0, context.numActions() - 2)(rng);
    if (other >= best.action) ++other;
  }
  state = before;
  return step(other) ? Step::SteppedPast : Step::Impossible;
}

}  // namespace

void removeDuplicateVectors(std::vector<AlphaVector>& gamma) {
  std::unordered_multimap<uint64_t, size_t> seen;
  seen.reserve(gamma.size() * 2);
  std::vector<AlphaVector> kept;
  kept.reserve(gamma.size());
  for (auto& alpha : gamma) {
    const uint64_t h = hashVector(alpha);
    bool duplicate = false;
    auto range = seen.equal_range(h);
    for (auto it = range.first; it != range.second && !duplicate; ++it) duplicate = sameVector(kept[it->second], alpha);
    if (duplicate) continue;
    seen.emplace(h, kept.size());
    kept.push_back(std::move(alpha));
  }
  gamma.swap(kept);
}

std::vector<SparseBelief> exploreBeliefs(const BackupContext& context, const SparseBelief& b0, size_t count,
                                         int depth, Rng& rng, const std::function<bool()>& stop) {
  return exploreBeliefs(context, b0, count, depth, rng, stop, std::numeric_limits<size_t>::max(), 0);
}

std::vector<SparseBelief> exploreBeliefs(const BackupContext& context, const SparseBelief& b0, size_t count, int depth,
                                         Rng& rng, const std::function<bool()>& stop, size_t maxSupport,
                                         size_t minCount, bool* supportLimited) {
  if (b0.size() == 0) throw ModelError("exploreBeliefs: the initial belief is empty");
  if (depth < 1) depth = 1;
  std::vector<SparseBelief> beliefs;
  std::unordered_multimap<uint64_t, size_t> seen;
  size_t support = 0;
  bool full = false;
  // steps in a row that find no new belief, after which the reachable set
  // counts as found: a model of 4 reachable beliefs asked for 10^7 spent
  // 5 * 10^8 steps looking (audit P)
  constexpr size_t kFruitlessSteps = 10000;
  size_t fruitless = 0;
  auto keep = [&](const SparseBelief& b) {
    ++fruitless;
    const uint64_t h = hashBelief(b);
    auto range = seen.equal_range(h);
    for (auto it = range.first; it != range.second; ++it)
      if (l1Distance(beliefs[it->second], b) < 1e-9) return;
    if (beliefs.size() >= minCount && support + b.size() > maxSupport) {
      full = true;
      return;
    }
    seen.emplace(h, beliefs.size());
    beliefs.push_back(b);
    support += b.size();
    fruitless = 0;
  };
  keep(b0);
  std::uniform_int_distribution<int> actionDist(0, context.numActions() - 1);
  const size_t maxSteps = 50 * std::max<size_t>(count, 1);
  SparseBelief b = b0, next;
  int state = sampleState(b0, rng);
  int step = 0;
  for (size_t n = 0; !full && beliefs.size() < count && n < maxSteps && fruitless < kFruitlessSteps; ++n) {
    if ((n & 63) == 0 && stop && stop()) break;
    if (step >= depth) {
      b = b0;
      state = sampleState(b0, rng);
      step = 0;
    }
    const int a = actionDist(rng);
    const int nextState = sampleNextState(context, state, a, rng);
    const int o = sampleObservation(context, nextState, a, rng);
    if (updateBelief(context, b, a, o, next) <= 0) {
      step = depth;  // numerically impossible: restart the trajectory
      continue;
    }
    keep(next);
    b.index.swap(next.index);
    b.mass.swap(next.mass);
    state = nextState;
    ++step;
  }
  if (supportLimited) *supportLimited = full;
  return beliefs;
}

bool BeliefSet::insert(const SparseBelief& b) {
  const uint64_t h = hashBelief(b);
  auto range = index_.equal_range(h);
  for (auto it = range.first; it != range.second; ++it)
    if (l1Distance(beliefs_[it->second], b) < 1e-9) return false;
  index_.emplace(h, beliefs_.size());
  beliefs_.push_back(b);
  return true;
}

std::vector<SparseBelief> greedyTrajectoryBeliefs(const BackupContext& context, const AlphaMatrix& gamma,
                                                  const std::vector<AlphaVector>& vectors, const SparseBelief& b0,
                                                  const GreedyRuns& runs, Rng& rng) {
  std::vector<SparseBelief> visited;
  if (gamma.empty() || b0.size() == 0) return visited;
  SparseBelief b, next;
  for (int run = 0; run < runs.trajectories; ++run) {
    b = b0;
    int state = sampleState(b0, rng);
    for (int t = 0; t < runs.depth; ++t) {
      // past a wait the run is no longer the policy's
      if (greedyStep(context, gamma, vectors, runs, b, state, rng, next) != Step::Followed) break;
      visited.push_back(next);
      std::swap(b, next);
    }
  }
  return visited;
}

size_t backUpGreedyTrajectories(const BackupContext& context, std::vector<AlphaVector>& vectors, AlphaMatrix& gamma,
                                const SparseBelief& b0, const GreedyRuns& runs, Rng& rng,
                                std::vector<SparseBelief>* visited, const std::function<bool()>& stop) {
  size_t added = 0;
  if (gamma.empty() || b0.size() == 0) return added;
  std::vector<SparseBelief> path;
  SparseBelief next;
  for (int run = 0; run < runs.trajectories; ++run) {
    path.assign(1, b0);
    int state = sampleState(b0, rng);
    size_t policyPart = 0;  // path[1..policyPart]: the beliefs the policy itself meets
    for (int t = 0; t < runs.depth; ++t) {
      const Step step = greedyStep(context, gamma, vectors, runs, path.back(), state, rng, next);
      if (step == Step::Impossible) break;
      if (step == Step::Followed && policyPart + 1 == path.size()) policyPart = path.size();
      path.push_back(next);
    }
    if (visited) visited->insert(visited->end(), path.begin() + 1, path.begin() + 1 + policyPart);
    // leaf to root: each backup sees the vectors its successors just gained
    for (size_t k = path.size(); k-- > 0;) {
      if (stop && stop()) return added;
      double old = 0, value = 0;
      gamma.argmax(path[k], &old);
      AlphaVector alpha = backup(context, gamma, path[k], &value);
      if (!(value > old + 1e-12 * std::max(1.0, std::abs(old)))) continue;
      gamma.append(alpha.values);
      vectors.push_back(std::move(alpha));
      ++added;
    }
  }
  return added;
}

std::vector<SparseBelief> greedyTrajectoryBeliefs(const BackupContext& context, const AlphaMatrix& gamma,
                                                  const std::vector<AlphaVector>& vectors, const SparseBelief& b0,
                                                  int trajectories, int depth, Rng& rng) {
  return greedyTrajectoryBeliefs(context, gamma, vectors, b0, GreedyRuns{trajectories, depth}, rng);
}

size_t backUpGreedyTrajectories(const BackupContext& context, std::vector<AlphaVector>& vectors, AlphaMatrix& gamma,
                                const SparseBelief& b0, int trajectories, int depth, Rng& rng,
                                std::vector<SparseBelief>* visited, const std::function<bool()>& stop) {
  return backUpGreedyTrajectories(context, vectors, gamma, b0, GreedyRuns{trajectories, depth}, rng, visited, stop);
}

std::optional<SolveStatus> TerminationWatch::reason(int64_t iterations) const {
  if (termination_.cancel && termination_.cancel->load()) return SolveStatus::Cancelled;
  if (clock_.seconds() >= termination_.timeLimitSeconds) return SolveStatus::TimeLimit;
  if (iterations >= termination_.maxIterations) return SolveStatus::IterationLimit;
  return std::nullopt;
}

SolveStatus TerminationWatch::interruption() const {
  return termination_.cancel && termination_.cancel->load() ? SolveStatus::Cancelled : SolveStatus::TimeLimit;
}

std::unique_ptr<const BackupContext> buildBackupContext(const Model& model, const TerminationWatch& watch) {
  try {
    return std::make_unique<const BackupContext>(model, [&] { return watch.interrupted(); });
  } catch (const Interrupted&) {
    return nullptr;
  }
}

bool TerminationWatch::interrupted() const {
  return (termination_.cancel && termination_.cancel->load()) || clock_.seconds() >= termination_.timeLimitSeconds;
}

}  // namespace semap::pomdp
