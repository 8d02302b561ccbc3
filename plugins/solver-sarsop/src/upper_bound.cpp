#include "upper_bound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace semap::sarsop {

namespace {

// Dense copy of a sparse belief for the ratio lookups of the sawtooth; the
// buffer is all zeros between uses.
std::vector<double>& denseScratch(int numStates) {
  thread_local std::vector<double> buffer;
  if (buffer.size() < static_cast<size_t>(numStates)) buffer.assign(static_cast<size_t>(numStates), 0.0);
  return buffer;
}

// The fast rejection test of evaluate() runs only where every product
// threshold * mass it forms is at least this, a normal number (its
// rounding-error bound fails in the subnormal range).
constexpr double kNormalFloor = 1e-300;

// Per state, the reward the IR factors can add at most: each factor's best
// commit reward there, or 0 (null).
Vector informationRewardBound(const pomdp::Model& model) {
  Vector bonus = Vector::Zero(model.numStates());
  for (const auto& factor : model.informationRewards) {
    Vector best = Vector::Zero(model.numStates());
    for (const auto& r : factor.rewards) best = best.cwiseMax(r);
    bonus += best;
  }
  return bonus;
}

}  // namespace

Eigen::MatrixXd fastInformedBound(const pomdp::BackupContext& context, double tolerance, double timeLimitSeconds,
                                  FibReport* report, const std::function<bool()>& stop) {
  const pomdp::Stopwatch clock;
  const int S = context.numStates(), A = context.numActions();
  const double g = context.discount();
  Eigen::MatrixXd R(S, A);
  const Vector bonus = informationRewardBound(context.model());
  for (int a = 0; a < A; ++a) R.col(a) = context.reward(a) + bonus;
  FibReport local;

  // MDP value iteration from the constant upper bound max R / (1 - g): each
  // iterate stays above V_MDP >= V_FIB, and decreases.
  Vector V = Vector::Constant(S, R.maxCoeff() / (1.0 - g));
  Vector next(S);
  Eigen::MatrixXd Q(S, A);
  const int maxIterations = 100000;
  for (int it = 0; it < maxIterations; ++it) {
    for (int a = 0; a < A; ++a) {
      Q.col(a) = R.col(a);
      Q.col(a).noalias() += g * (context.transition(a) * V);
    }
    next = Q.rowwise().maxCoeff();
    const double change = (next - V).cwiseAbs().maxCoeff();
    V.swap(next);
    ++local.mdpIterations;
    if (change < tolerance || clock.seconds() > 0.3 * timeLimitSeconds || (stop && stop())) break;
  }
  // Q_MDP = R + g T V >= Q_FIB: the start of the FIB iteration.
  for (int a = 0; a < A; ++a) {
    Q.col(a) = R.col(a);
    Q.col(a).noalias() += g * (context.transition(a) * V);
  }

  Eigen::MatrixXd Qnext(S, A), projected(S, A);
  for (int it = 0; it < maxIterations; ++it) {
    for (int a = 0; a < A; ++a) {
      Vector col = R.col(a);
      for (int o : context.possibleObservations(a)) {
        projected.noalias() = context.projection(a, o) * Q;
        col.noalias() += g * projected.rowwise().maxCoeff();
      }
      Qnext.col(a) = col;
    }
    local.residual = (Qnext - Q).cwiseAbs().maxCoeff();
    Q.swap(Qnext);
    ++local.fibIterations;
    if (local.residual < tolerance) break;
    if (clock.seconds() > timeLimitSeconds || (stop && stop())) {
      local.complete = false;
      break;
    }
  }
  if (report) *report = local;
  return Q;
}

int64_t UpperBound::add(const SparseBelief& b, double value) {
  const double corner = b.dot(corners_);
  const double excess = value - corner;
  // below the corners' interpolation by more than 1e-12, relative below 1
  // (absolute, it kept values of 1e-11 from adding any point, audit P)
  const double floor = 1e-12 * std::min(1.0, std::max(std::abs(value), std::abs(corner)));
  if (!(excess < -floor) || b.index.empty()) return -1;
  Point point{{}, b.index.front(), 0, 0.0, 0.0, excess, true};
  point.entries.reserve(b.index.size());
  for (size_t k = 0; k < b.index.size(); ++k) point.entries.push_back(Entry{b.index[k], b.mass[k]});
  std::stable_sort(point.entries.begin(), point.entries.end(),
                   [](const Entry& x, const Entry& y) { return x.mass > y.mass; });
  point.topState = point.entries.front().state;
  point.topMass = point.entries.front().mass;
  point.minMass = point.entries.back().mass;
  points_.push_back(std::move(point));
  index(static_cast<uint32_t>(points_.size() - 1));
  return static_cast<int64_t>(points_.size() - 1);
}

void UpperBound::index(uint32_t i) { byFirstState_[static_cast<size_t>(points_[i].firstState)].push_back(i); }

void UpperBound::kill(int64_t i) {
  if (i < 0 || static_cast<size_t>(i) >= points_.size() || !points_[i].alive) return;
  points_[i].alive = false;
  points_[i].entries = std::vector<Entry>{};
  ++dead_;
}

double UpperBound::evaluate(const SparseBelief& b, UpperCache& cache) const {
  if (!cache.cornerDone) {
    cache.value = std::min(cache.value, b.dot(corners_));
    cache.cornerDone = true;
  }
  const size_t n = points_.size();
  if (cache.checked >= n) return cache.value;
  const double cornerValue = b.dot(corners_);
  std::vector<double>& dense = denseScratch(static_cast<int>(corners_.size()));
  for (size_t k = 0; k < b.index.size(); ++k) dense[b.index[k]] = b.mass[k];
  double best = cache.value;
  // The point lowers the bound only if phi = min_s b(s)/b_i(s) > need =
  // (best - cornerValue) / excess. A first pass, by multiplication, rejects
  // the point as soon as one state shows b(s)/b_i(s) < need: the threshold is
  // lowered by 4 ulps so that b(s) < t b_i(s) in floating point implies that
  // the rounded quotient is below need too, so the pass rejects only points
  // that the exact test rejects. (Near the subnormal range that bound fails:
  // where need times the point's smallest mass is below kNormalFloor the
  // pass is skipped.) The few points it lets through get the exact
  // minimum ratio. The minimum over the points is the same in any order: a
  // point skipped could not go under the best value at the time, nor under
  // the last.
  constexpr double kShrink = 1.0 - 4.0 * std::numeric_limits<double>::epsilon();
  for (const int s : b.index) {
    const std::vector<uint32_t>& list = byFirstState_[static_cast<size_t>(s)];
    for (auto it = std::lower_bound(list.begin(), list.end(), cache.checked); it != list.end(); ++it) {
      const Point& p = points_[*it];
      if (!p.alive) continue;
      const double need = (best - cornerValue) / p.excess;
      if (need >= 1.0) continue;
      if (need * p.minMass >= kNormalFloor) {
        const double threshold = need * kShrink;
        if (dense[p.topState] < threshold * p.topMass) continue;
        const Entry* const end = p.entries.data() + p.entries.size();
        const Entry* e = p.entries.data() + 1;
        while (e != end && !(dense[e->state] < threshold * e->mass)) ++e;
        if (e != end) continue;
      }
      double phi = 1.0;
      for (const Entry& x : p.entries) phi = std::min(phi, dense[x.state] / x.mass);
      if (phi > need) best = cornerValue + phi * p.excess;
    }
  }
  for (size_t k = 0; k < b.index.size(); ++k) dense[b.index[k]] = 0.0;
  cache.value = best;
  cache.checked = static_cast<uint32_t>(n);
  return best;
}

std::vector<int64_t> UpperBound::compact(std::vector<uint32_t>& keptBefore) {
  const size_t n = points_.size();
  std::vector<int64_t> map(n, -1);
  keptBefore.assign(n + 1, 0);
  size_t next = 0;
  for (size_t i = 0; i < n; ++i) {
    keptBefore[i] = static_cast<uint32_t>(next);
    if (!points_[i].alive) continue;
    map[i] = static_cast<int64_t>(next);
    if (next != i) points_[next] = std::move(points_[i]);
    ++next;
  }
  keptBefore[n] = static_cast<uint32_t>(next);
  points_.resize(next);
  dead_ = 0;
  for (auto& list : byFirstState_) list.clear();
  for (size_t i = 0; i < next; ++i) index(static_cast<uint32_t>(i));
  return map;
}

void remapUpperCache(UpperCache& cache, const std::vector<uint32_t>& keptBefore) {
  cache.checked = keptBefore[std::min<size_t>(cache.checked, keptBefore.size() - 1)];
}

}  // namespace semap::sarsop
