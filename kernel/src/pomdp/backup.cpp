// Point-based backups shared by the alpha-vector solvers. The inner loops work
// on belief supports (index/mass arrays) and thread-local scratch space so a
// backup allocates nothing once the scratch has grown to the model's size.

#include "semap/pomdp/backup.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "semap/core/simd.hpp"

namespace semap::pomdp {

// ---- SparseBelief -------------------------------------------------------------

void SparseBelief::assign(const Vector& b) {
  index.clear();
  mass.clear();
  for (Eigen::Index s = 0; s < b.size(); ++s) {
    if (b[s] > 0) {
      index.push_back(static_cast<int>(s));
      mass.push_back(b[s]);
    }
  }
}

double SparseBelief::dot(const Vector& v) const {
  double sum = 0;
  for (size_t k = 0; k < index.size(); ++k) sum += mass[k] * v[index[k]];
  return sum;
}

Vector SparseBelief::dense(int numStates) const {
  Vector b = Vector::Zero(numStates);
  for (size_t k = 0; k < index.size(); ++k) b[index[k]] = mass[k];
  return b;
}

// ---- BackupContext ------------------------------------------------------------

BackupContext::BackupContext(const Model& model) : BackupContext(model, std::function<bool()>()) {}

BackupContext::BackupContext(const Model& model, const std::function<bool()>& stop)
    : model_(&model),
      numStates_(model.numStates()),
      numActions_(model.numActions()),
      numObservations_(model.numObservations()) {
  const int S = numStates_, A = numActions_, O = numObservations_;
  if (S == 0 || A == 0 || O == 0)
    throw ModelError("backup: the model '" + model.name + "' has no states, actions or observations");
  if (static_cast<int>(model.transition.size()) != A || static_cast<int>(model.observation.size()) != A)
    throw ModelError("backup: the model '" + model.name + "' needs one transition and one observation matrix per action");
  if (model.reward.rows() != S || model.reward.cols() != A)
    throw ModelError("backup: the reward matrix of '" + model.name + "' is not |S| x |A|");
  for (int a = 0; a < A; ++a) {
    if (model.transition[a].rows() != S || model.transition[a].cols() != S)
      throw ModelError("backup: T of action '" + model.actionNames[a] + "' is not |S| x |S|");
    if (model.observation[a].rows() != S || model.observation[a].cols() != O)
      throw ModelError("backup: O of action '" + model.actionNames[a] + "' is not |S| x |O|");
  }
  for (const auto& factor : model.informationRewards)
    for (const auto& r : factor.rewards)
      if (r.size() != S) throw ModelError("backup: an IR reward vector of '" + factor.name + "' is not of size |S|");

  projection_.resize(static_cast<size_t>(A) * O);
  possible_.resize(A);
  reward_.resize(A);
  std::vector<std::vector<Eigen::Triplet<double>>> triplets(O);
  auto checkStop = [&] {
    if (stop && stop())
      throw Interrupted("backup: stopped while building the tables of '" + model.name + "' (" + std::to_string(S) +
                        " states)");
  };
  constexpr int kStatesPerCheck = 4096;
  for (int a = 0; a < A; ++a) {
    checkStop();
    reward_[a] = model.reward.col(a);
    for (auto& t : triplets) t.clear();
    const SparseMatrix& T = model.transition[a];
    const SparseMatrix& Ob = model.observation[a];
    for (int s = 0; s < S; ++s) {
      if ((s + 1) % kStatesPerCheck == 0) checkStop();
      for (SparseMatrix::InnerIterator t(T, s); t; ++t) {
        if (t.value() == 0) continue;
        const int next = static_cast<int>(t.col());
        for (SparseMatrix::InnerIterator o(Ob, next); o; ++o)
          if (o.value() != 0) triplets[o.col()].emplace_back(s, next, t.value() * o.value());
      }
    }
    for (int o = 0; o < O; ++o) {
      checkStop();
      SparseMatrix& M = projection_[static_cast<size_t>(a) * O + o];
      M.resize(S, S);
      M.setFromTriplets(triplets[o].begin(), triplets[o].end());
      M.makeCompressed();
      if (M.nonZeros() > 0) possible_[a].push_back(o);
    }
  }

  minDomainReward_ = model.reward.minCoeff();
  maxReward_ = -std::numeric_limits<double>::infinity();
  for (int s = 0; s < S; ++s) {
    double best = model.reward.row(s).maxCoeff();
    for (const auto& factor : model.informationRewards) {
      double factorBest = 0;
      for (const auto& r : factor.rewards) factorBest = std::max(factorBest, r[s]);
      best += factorBest;
    }
    maxReward_ = std::max(maxReward_, best);
  }
}

// ---- AlphaMatrix ---------------------------------------------------------------

namespace {

// Per-thread scratch: grown to the model's size once, then reused.
struct Workspace {
  Vector predicted;                         // dense |S|, kept all-zero between uses
  std::vector<char> touchedMark;            // |S|
  std::vector<int> touched;                 // states with predicted mass
  std::vector<std::vector<int>> bucketIndex;    // per observation: support of b_ao
  std::vector<std::vector<double>> bucketMass;  // per observation: unnormalised mass
  std::vector<size_t> chosen;               // per (action, observation): chosen vector
  Vector column;                            // one alpha vector unpacked from a matrix
  Vector accumulator;                       // the vector being built
  std::vector<int> irChoices;

  void ensure(int S, int O, int A) {
    if (predicted.size() != S) {
      predicted = Vector::Zero(S);
      touchedMark.assign(S, 0);
    }
    if (static_cast<int>(bucketIndex.size()) < O) {
      bucketIndex.resize(O);
      bucketMass.resize(O);
    }
    if (chosen.size() < static_cast<size_t>(A) * O) chosen.resize(static_cast<size_t>(A) * O);
  }
};

Workspace& workspace() {
  thread_local Workspace w;
  return w;
}

// Predicts b through T_a and splits the result by observation into the
// workspace's buckets (unnormalised b_ao, increasing state order).
void splitByObservation(const BackupContext& ctx, const int* index, const double* mass, size_t n, int action,
                        Workspace& w) {
  const SparseMatrix& T = ctx.transition(action);
  const SparseMatrix& Ob = ctx.observation(action);
  for (int o : ctx.possibleObservations(action)) {
    w.bucketIndex[o].clear();
    w.bucketMass[o].clear();
  }
  w.touched.clear();
  for (size_t k = 0; k < n; ++k) {
    const double m = mass[k];
    for (SparseMatrix::InnerIterator t(T, index[k]); t; ++t) {
      const int next = static_cast<int>(t.col());
      w.predicted[next] += m * t.value();
      if (!w.touchedMark[next]) {
        w.touchedMark[next] = 1;
        w.touched.push_back(next);
      }
    }
  }
  // Moves that keep the state order (a robot's move in a generated model
  // maps increasing states to increasing states) need no sort.
  if (!std::is_sorted(w.touched.begin(), w.touched.end())) std::sort(w.touched.begin(), w.touched.end());
  for (int next : w.touched) {
    const double p = w.predicted[next];
    w.predicted[next] = 0;
    w.touchedMark[next] = 0;
    if (p <= 0) continue;
    for (SparseMatrix::InnerIterator o(Ob, next); o; ++o) {
      const double v = p * o.value();
      if (v > 0) {
        w.bucketIndex[o.col()].push_back(next);
        w.bucketMass[o.col()].push_back(v);
      }
    }
  }
}

// Chooses among the vectors of a std::vector<AlphaVector>.
struct VectorSelector {
  const std::vector<AlphaVector>& gamma;
  size_t size() const { return gamma.size(); }
  size_t argmax(const int* index, const double* mass, size_t n, double* value) const {
    size_t best = 0;
    double bestValue = -std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < gamma.size(); ++j) {
      const double* alpha = gamma[j].values.data();
      double v = 0;
      for (size_t k = 0; k < n; ++k) v += mass[k] * alpha[index[k]];
      if (v > bestValue) {
        bestValue = v;
        best = j;
      }
    }
    if (value) *value = bestValue;
    return best;
  }
  const Vector& vector(size_t j, Workspace&) const { return gamma[j].values; }
};

// The values of all |S| x N columns of the row-major `base` (row stride
// `stride`) at the belief, sum_k mass[k] G(index[k], j) accumulated in k order
// for every j (as a row-by-row pass would, so the sums are the same to the
// bit), 16 columns at a time with the partial sums in registers; the maximum
// is taken on the fly, lowest index on ties. The loop has an AVX2 and a
// baseline clone (semap/core/simd.hpp), with the same sums to the bit.
SEMAP_SIMD_CLONES
size_t tiledArgmax(const double* base, size_t stride, size_t N, const int* index, const double* mass, size_t n,
                   double* value) {
  // four doubles per packet: one AVX2 register, two SSE2 ones in the baseline
  typedef double Packet4 __attribute__((vector_size(4 * sizeof(double))));
  size_t best = 0;
  double bestValue = 0;
  auto consider = [&](const double* acc, size_t j0, size_t w) {
    if (j0 == 0) bestValue = acc[0];
    for (size_t t = 0; t < w; ++t)
      if (acc[t] > bestValue) {
        bestValue = acc[t];
        best = j0 + t;
      }
  };
  constexpr size_t W = 16;
  size_t j0 = 0;
  for (; j0 + W <= N; j0 += W) {
    Packet4 a0{}, a1{}, a2{}, a3{};
    for (size_t k = 0; k < n; ++k) {
      const Packet4 m = Packet4{mass[k], mass[k], mass[k], mass[k]};
      const double* g = base + static_cast<size_t>(index[k]) * stride + j0;
      Packet4 g0, g1, g2, g3;
      std::memcpy(&g0, g, sizeof g0);
      std::memcpy(&g1, g + 4, sizeof g1);
      std::memcpy(&g2, g + 8, sizeof g2);
      std::memcpy(&g3, g + 12, sizeof g3);
      a0 += m * g0;
      a1 += m * g1;
      a2 += m * g2;
      a3 += m * g3;
    }
    // Most tiles hold no vector above the best so far: tell them by one
    // vector compare instead of sixteen scalar ones. (The same test as the
    // scan's, acc > best, so the choice is the same, NaNs included.)
    if (j0 > 0) {
      const Packet4 b = Packet4{bestValue, bestValue, bestValue, bestValue};
      const auto above = (a0 > b) | (a1 > b) | (a2 > b) | (a3 > b);
      if (!(above[0] | above[1] | above[2] | above[3])) continue;
    }
    double acc[W];
    std::memcpy(acc, &a0, sizeof a0);
    std::memcpy(acc + 4, &a1, sizeof a1);
    std::memcpy(acc + 8, &a2, sizeof a2);
    std::memcpy(acc + 12, &a3, sizeof a3);
    consider(acc, j0, W);
  }
  if (j0 < N) {
    const size_t w = N - j0;
    double acc[W] = {};
    for (size_t k = 0; k < n; ++k) {
      const double m = mass[k];
      const double* g = base + static_cast<size_t>(index[k]) * stride + j0;
      for (size_t t = 0; t < w; ++t) acc[t] += m * g[t];
    }
    consider(acc, j0, w);
  }
  if (value) *value = bestValue;
  return best;
}

// Chooses among the columns of an AlphaMatrix.
struct MatrixSelector {
  const AlphaMatrix& gamma;
  size_t size() const { return gamma.size(); }
  // The values of all vectors at the belief, sum_k mass[k] G(index[k], j)
  // accumulated in k order for every j (as a row-by-row pass would, so the
  // sums are the same to the bit), computed 16 columns at a time with the
  // partial sums in registers; the maximum is taken on the fly, lowest index
  // on ties.
  size_t argmax(const int* index, const double* mass, size_t n, double* value) const {
    const auto G = gamma.values();
    return tiledArgmax(G.data(), static_cast<size_t>(G.outerStride()), static_cast<size_t>(G.cols()), index, mass, n,
                       value);
  }
  const Vector& vector(size_t j, Workspace& w) const {
    w.column = gamma.values().col(static_cast<Eigen::Index>(j));
    return w.column;
  }
};

double irChoicesAt(const BackupContext& ctx, const int* index, const double* mass, size_t n, std::vector<int>& choices) {
  const auto& factors = ctx.model().informationRewards;
  choices.assign(factors.size(), -1);
  double total = 0;
  for (size_t i = 0; i < factors.size(); ++i) {
    double best = 0;  // null
    for (size_t c = 0; c < factors[i].rewards.size(); ++c) {
      const double* r = factors[i].rewards[c].data();
      double v = 0;
      for (size_t k = 0; k < n; ++k) v += mass[k] * r[index[k]];
      if (v > best) {
        best = v;
        choices[i] = static_cast<int>(c);
      }
    }
    total += best;
  }
  return total;
}

template <typename Selector>
AlphaVector backupImpl(const BackupContext& ctx, const Selector& gamma, const int* index, const double* mass, size_t n,
                       double* valueOut) {
  if (gamma.size() == 0) throw Error("backup: the value function has no alpha vectors");
  const int S = ctx.numStates(), A = ctx.numActions(), O = ctx.numObservations();
  const double discount = ctx.discount();
  Workspace& w = workspace();
  w.ensure(S, O, A);

  // The fallback for observations impossible at b: any vector keeps the
  // result a valid lower bound; the one best at b itself is a sensible guess.
  bool haveFallback = false;
  size_t fallback = 0;

  int bestAction = 0;
  double bestValue = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < A; ++a) {
    splitByObservation(ctx, index, mass, n, a, w);
    const Vector& r = ctx.reward(a);
    double value = 0;
    for (size_t k = 0; k < n; ++k) value += mass[k] * r[index[k]];
    double future = 0;
    for (int o : ctx.possibleObservations(a)) {
      const auto& bi = w.bucketIndex[o];
      size_t choice;
      if (bi.empty()) {
        if (!haveFallback) {
          fallback = gamma.argmax(index, mass, n, nullptr);
          haveFallback = true;
        }
        choice = fallback;
      } else {
        double v = 0;
        choice = gamma.argmax(bi.data(), w.bucketMass[o].data(), bi.size(), &v);
        future += v;
      }
      w.chosen[static_cast<size_t>(a) * O + o] = choice;
    }
    value += discount * future;
    if (value > bestValue) {
      bestValue = value;
      bestAction = a;
    }
  }

  AlphaVector result;
  result.action = bestAction;
  w.accumulator = ctx.reward(bestAction);
  for (int o : ctx.possibleObservations(bestAction)) {
    const Vector& alpha = gamma.vector(w.chosen[static_cast<size_t>(bestAction) * O + o], w);
    w.accumulator.noalias() += discount * (ctx.projection(bestAction, o) * alpha);
  }
  if (ctx.hasInformationRewards()) {
    // Factored IR term: each factor's best choice at b, independently; the
    // same vector is added to every alpha_a, so it does not change which
    // domain action is best and is added once, to the winner.
    bestValue += irChoicesAt(ctx, index, mass, n, result.irChoices);
    const auto& factors = ctx.model().informationRewards;
    for (size_t i = 0; i < factors.size(); ++i)
      if (result.irChoices[i] >= 0) w.accumulator += factors[i].rewards[result.irChoices[i]];
  }
  result.values = w.accumulator;
  if (valueOut) *valueOut = bestValue;
  return result;
}

}  // namespace

void AlphaMatrix::assign(const std::vector<AlphaVector>& vectors) {
  count_ = 0;
  if (vectors.empty()) {
    values_.resize(0, 0);
    return;
  }
  const Eigen::Index S = vectors.front().values.size();
  values_.resize(S, static_cast<Eigen::Index>(vectors.size()));
  for (size_t j = 0; j < vectors.size(); ++j) {
    if (vectors[j].values.size() != S) throw Error("AlphaMatrix: alpha vectors of different sizes");
    values_.col(static_cast<Eigen::Index>(j)) = vectors[j].values;
  }
  count_ = vectors.size();
}

void AlphaMatrix::append(const Vector& alpha) {
  if (count_ > 0 && alpha.size() != values_.rows()) throw Error("AlphaMatrix: alpha vectors of different sizes");
  const auto n = static_cast<Eigen::Index>(count_);
  if (count_ == 0 || n == values_.cols()) {
    Storage grown(alpha.size(), std::max<Eigen::Index>(8, 2 * n));
    if (n > 0) grown.leftCols(n) = values_.leftCols(n);
    values_.swap(grown);
  }
  values_.col(n) = alpha;
  ++count_;
}

size_t AlphaMatrix::argmax(const SparseBelief& b, double* value) const {
  if (empty()) throw Error("AlphaMatrix: the value function has no alpha vectors");
  return MatrixSelector{*this}.argmax(b.index.data(), b.mass.data(), b.size(), value);
}

// ---- values and backups --------------------------------------------------------

size_t bestVector(const std::vector<AlphaVector>& gamma, const SparseBelief& b, double* value) {
  if (gamma.empty()) throw Error("bestVector: the value function has no alpha vectors");
  return VectorSelector{gamma}.argmax(b.index.data(), b.mass.data(), b.size(), value);
}

double valueAt(const std::vector<AlphaVector>& gamma, const Vector& b) {
  double v = 0;
  bestVector(gamma, SparseBelief(b), &v);
  return v;
}

AlphaVector backup(const BackupContext& context, const std::vector<AlphaVector>& gamma, const Vector& b,
                   double* value) {
  if (b.size() != context.numStates()) throw Error("backup: the belief is not of size |S|");
  const SparseBelief support(b);
  return backupImpl(context, VectorSelector{gamma}, support.index.data(), support.mass.data(), support.size(), value);
}

AlphaVector backup(const BackupContext& context, const AlphaMatrix& gamma, const SparseBelief& b, double* value) {
  return backupImpl(context, MatrixSelector{gamma}, b.index.data(), b.mass.data(), b.size(), value);
}

std::vector<AlphaVector> backupAll(const BackupContext& context, const AlphaMatrix& gamma,
                                   const std::vector<SparseBelief>& beliefs, std::vector<double>* values) {
  std::vector<AlphaVector> result(beliefs.size());
  if (values) values->assign(beliefs.size(), 0.0);
  parallel::forEach(0, beliefs.size(), [&](size_t i) {
    double v = 0;
    result[i] = backup(context, gamma, beliefs[i], &v);
    if (values) (*values)[i] = v;
  });
  return result;
}

std::vector<double> valuesAt(const AlphaMatrix& gamma, const std::vector<SparseBelief>& beliefs) {
  if (gamma.empty()) throw Error("valuesAt: the value function has no alpha vectors");
  std::vector<double> result(beliefs.size(), 0.0);
  parallel::forEach(0, beliefs.size(), [&](size_t i) { gamma.argmax(beliefs[i], &result[i]); });
  return result;
}

double bestInformationChoices(const BackupContext& context, const SparseBelief& b, std::vector<int>& choices) {
  return irChoicesAt(context, b.index.data(), b.mass.data(), b.size(), choices);
}

// ---- successors --------------------------------------------------------------

std::vector<BeliefSuccessor> successors(const BackupContext& context, const SparseBelief& b, int action,
                                        double minProbability) {
  Workspace& w = workspace();
  w.ensure(context.numStates(), context.numObservations(), context.numActions());
  splitByObservation(context, b.index.data(), b.mass.data(), b.size(), action, w);
  std::vector<BeliefSuccessor> result;
  for (int o : context.possibleObservations(action)) {
    const auto& bi = w.bucketIndex[o];
    if (bi.empty()) continue;
    double p = 0;
    for (double m : w.bucketMass[o]) p += m;
    if (p <= minProbability) continue;
    BeliefSuccessor next;
    next.observation = o;
    next.probability = p;
    next.belief.index = bi;
    next.belief.mass = w.bucketMass[o];
    for (double& m : next.belief.mass) m /= p;
    result.push_back(std::move(next));
  }
  return result;
}

double observationProbability(const BackupContext& context, const SparseBelief& b, int action, int observation) {
  const SparseMatrix& M = context.projection(action, observation);
  double p = 0;
  for (size_t k = 0; k < b.size(); ++k)
    for (SparseMatrix::InnerIterator it(M, b.index[k]); it; ++it) p += b.mass[k] * it.value();
  return p;
}

double updateBelief(const BackupContext& context, const SparseBelief& b, int action, int observation,
                    SparseBelief& out) {
  out.index.clear();
  out.mass.clear();
  if (observation < 0 || observation >= context.numObservations())
    throw Error("updateBelief: observation index " + std::to_string(observation) + " out of range");
  Workspace& w = workspace();
  w.ensure(context.numStates(), context.numObservations(), context.numActions());
  splitByObservation(context, b.index.data(), b.mass.data(), b.size(), action, w);
  const auto& bi = w.bucketIndex[observation];
  const auto& possible = context.possibleObservations(action);
  if (!std::binary_search(possible.begin(), possible.end(), observation) || bi.empty()) return 0.0;
  double p = 0;
  for (double m : w.bucketMass[observation]) p += m;
  if (p <= 0) return 0.0;
  out.index = bi;
  out.mass = w.bucketMass[observation];
  for (double& m : out.mass) m /= p;
  return p;
}

// ---- sampling ------------------------------------------------------------------

namespace {
double uniform01(Rng& rng) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng); }

int sampleRow(const SparseMatrix& M, int row, Rng& rng, const char* what) {
  double total = 0;
  for (SparseMatrix::InnerIterator it(M, row); it; ++it) total += it.value();
  if (total <= 0) throw ModelError(std::string("sampling: an empty ") + what + " row " + std::to_string(row));
  const double u = uniform01(rng) * total;
  double cumulative = 0;
  int last = -1;
  for (SparseMatrix::InnerIterator it(M, row); it; ++it) {
    if (it.value() <= 0) continue;
    cumulative += it.value();
    last = static_cast<int>(it.col());
    if (u < cumulative) return last;
  }
  return last;  // rounding: u landed on the total
}
}  // namespace

int sampleState(const SparseBelief& b, Rng& rng) {
  if (b.size() == 0) throw ModelError("sampleState: empty belief");
  double total = 0;
  for (double m : b.mass) total += m;
  const double u = uniform01(rng) * total;
  double cumulative = 0;
  for (size_t k = 0; k < b.size(); ++k) {
    cumulative += b.mass[k];
    if (u < cumulative) return b.index[k];
  }
  return b.index.back();
}

int sampleNextState(const BackupContext& context, int state, int action, Rng& rng) {
  return sampleRow(context.transition(action), state, rng, "transition");
}

int sampleObservation(const BackupContext& context, int nextState, int action, Rng& rng) {
  return sampleRow(context.observation(action), nextState, rng, "observation");
}

double l1Distance(const SparseBelief& a, const SparseBelief& b) {
  double d = 0;
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a.index[i] == b.index[j]) {
      d += std::abs(a.mass[i++] - b.mass[j++]);
    } else if (a.index[i] < b.index[j]) {
      d += std::abs(a.mass[i++]);
    } else {
      d += std::abs(b.mass[j++]);
    }
  }
  for (; i < a.size(); ++i) d += std::abs(a.mass[i]);
  for (; j < b.size(); ++j) d += std::abs(b.mass[j]);
  return d;
}

// ---- pruning and initial bounds --------------------------------------------------

void prunePointwiseDominated(std::vector<AlphaVector>& gamma, double epsilon) {
  const size_t n = gamma.size();
  std::vector<char> removed(n, 0);
  // alpha_i is dominated by alpha_j when alpha_i <= alpha_j + eps everywhere;
  // on exact ties the earlier vector survives.
  auto dominates = [&](const Vector& big, const Vector& small) {
    for (Eigen::Index s = 0; s < big.size(); ++s)
      if (small[s] > big[s] + epsilon) return false;
    return true;
  };
  for (size_t i = 0; i < n; ++i) {
    if (removed[i]) continue;
    for (size_t j = 0; j < n; ++j) {
      if (i == j || removed[j]) continue;
      if (dominates(gamma[j].values, gamma[i].values)) {
        // a mutual domination (equal within eps): keep the lower index
        if (j > i && dominates(gamma[i].values, gamma[j].values)) continue;
        removed[i] = 1;
        break;
      }
    }
  }
  size_t out = 0;
  for (size_t i = 0; i < n; ++i)
    if (!removed[i]) {
      if (out != i) gamma[out] = std::move(gamma[i]);
      ++out;
    }
  gamma.resize(out);
}

std::vector<AlphaVector> blindPolicyVectors(const BackupContext& context, double tolerance, int maxIterations) {
  return blindPolicyVectors(context, tolerance, maxIterations, std::function<bool()>());
}

std::vector<AlphaVector> blindPolicyVectors(const BackupContext& context, double tolerance, int maxIterations,
                                            const std::function<bool()>& stop) {
  const double g = context.discount();
  const size_t numFactors = context.model().informationRewards.size();
  std::vector<AlphaVector> result;
  result.reserve(context.numActions());
  Vector next;
  for (int a = 0; a < context.numActions(); ++a) {
    const Vector& r = context.reward(a);
    // start from a lower bound, so every iterate is one and they increase
    AlphaVector alpha;
    alpha.action = a;
    alpha.irChoices.assign(numFactors, -1);
    alpha.values = Vector::Constant(context.numStates(), r.minCoeff() / (1.0 - g));
    for (int it = 0; it < maxIterations; ++it) {
      if (stop && stop()) break;  // every iterate is a lower bound
      next = r;
      next.noalias() += g * (context.transition(a) * alpha.values);
      const double change = (next - alpha.values).cwiseAbs().maxCoeff();
      alpha.values.swap(next);
      if (change < tolerance) break;
    }
    result.push_back(std::move(alpha));
  }
  return result;
}

AlphaVector minRewardVector(const BackupContext& context) { return minRewardVector(context.model()); }

AlphaVector minRewardVector(const Model& model) {
  const auto& R = model.reward;
  if (R.size() == 0) throw ModelError("the model '" + model.name + "' has no rewards");
  AlphaVector alpha;
  alpha.values = Vector::Constant(R.rows(), R.minCoeff() / (1.0 - model.discount));
  // the action whose worst reward is highest: executing it forever earns at least the vector
  double best = -std::numeric_limits<double>::infinity();
  for (Eigen::Index a = 0; a < R.cols(); ++a)
    if (R.col(a).minCoeff() > best) {
      best = R.col(a).minCoeff();
      alpha.action = static_cast<int>(a);
    }
  alpha.irChoices.assign(model.informationRewards.size(), -1);
  return alpha;
}

}  // namespace semap::pomdp
