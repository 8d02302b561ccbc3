#include "lower_bound.hpp"

#include <algorithm>

namespace semap::sarsop {

namespace {
// Scratch for incremental evaluation, one per thread (evaluations run in
// parallel over beliefs).
std::vector<double>& scratch() {
  thread_local std::vector<double> buffer;
  return buffer;
}
}  // namespace

void LowerBound::grow() {
  const size_t newCapacity = std::max<size_t>(16, capacity_ * 2);
  std::vector<double> next(static_cast<size_t>(numStates_) * newCapacity, 0.0);
  const size_t n = actions_.size();
  for (int s = 0; s < numStates_; ++s)
    std::copy_n(data_.data() + static_cast<size_t>(s) * capacity_, n, next.data() + static_cast<size_t>(s) * newCapacity);
  data_.swap(next);
  capacity_ = newCapacity;
}

uint32_t LowerBound::add(const Vector& values, int action, const std::vector<int>& irChoices, int witness) {
  if (actions_.size() == capacity_) grow();
  const size_t j = actions_.size();
  for (int s = 0; s < numStates_; ++s) data_[static_cast<size_t>(s) * capacity_ + j] = values[s];
  actions_.push_back(action);
  irChoices_.push_back(irChoices);
  witness_.push_back(witness);
  return static_cast<uint32_t>(j);
}

double LowerBound::evaluate(const SparseBelief& b, LowerCache& cache) const {
  const size_t n = actions_.size();
  if (cache.checked >= n) return cache.value;
  const size_t from = cache.checked, count = n - from;
  std::vector<double>& acc = scratch();
  acc.assign(count, 0.0);
  double* __restrict out = acc.data();
  const double* base = data_.data() + from;
  const size_t support = b.index.size();
  const int* index = b.index.data();
  const double* mass = b.mass.data();
  // four states of the support per pass over the accumulator: the loop is
  // bound by loads and stores of `out`, not by arithmetic
  size_t k = 0;
  for (; k + 4 <= support; k += 4) {
    const double m0 = mass[k], m1 = mass[k + 1], m2 = mass[k + 2], m3 = mass[k + 3];
    const double* __restrict r0 = base + static_cast<size_t>(index[k]) * capacity_;
    const double* __restrict r1 = base + static_cast<size_t>(index[k + 1]) * capacity_;
    const double* __restrict r2 = base + static_cast<size_t>(index[k + 2]) * capacity_;
    const double* __restrict r3 = base + static_cast<size_t>(index[k + 3]) * capacity_;
#pragma GCC ivdep
    for (size_t j = 0; j < count; ++j) out[j] += m0 * r0[j] + m1 * r1[j] + m2 * r2[j] + m3 * r3[j];
  }
  for (; k < support; ++k) {
    const double m = mass[k];
    const double* __restrict r = base + static_cast<size_t>(index[k]) * capacity_;
#pragma GCC ivdep
    for (size_t j = 0; j < count; ++j) out[j] += m * r[j];
  }
  for (size_t j = 0; j < count; ++j) {
    if (out[j] > cache.value) {
      cache.value = out[j];
      cache.best = static_cast<uint32_t>(from + j);
    }
  }
  cache.checked = static_cast<uint32_t>(n);
  return cache.value;
}

double LowerBound::dot(uint32_t j, const SparseBelief& b) const {
  double v = 0;
  for (size_t k = 0; k < b.index.size(); ++k) v += b.mass[k] * at(b.index[k], j);
  return v;
}

void LowerBound::copyVector(uint32_t j, Vector& out) const {
  out.resize(numStates_);
  for (int s = 0; s < numStates_; ++s) out[s] = at(s, j);
}

std::vector<int64_t> LowerBound::compact(const std::vector<char>& keep) {
  const size_t n = actions_.size();
  std::vector<int64_t> map(n, -1);
  size_t next = 0;
  for (size_t j = 0; j < n; ++j) {
    if (!keep[j]) continue;
    map[j] = static_cast<int64_t>(next);
    if (next != j) {
      for (int s = 0; s < numStates_; ++s) {
        double* r = data_.data() + static_cast<size_t>(s) * capacity_;
        r[next] = r[j];
      }
      actions_[next] = actions_[j];
      irChoices_[next] = std::move(irChoices_[j]);
      witness_[next] = witness_[j];
    }
    ++next;
  }
  actions_.resize(next);
  irChoices_.resize(next);
  witness_.resize(next);
  return map;
}

pomdp::Policy LowerBound::toPolicy() const {
  pomdp::Policy policy;
  policy.numStates = numStates_;
  policy.vectors.reserve(size());
  for (uint32_t j = 0; j < size(); ++j) {
    pomdp::AlphaVector alpha;
    copyVector(j, alpha.values);
    alpha.action = actions_[j];
    alpha.irChoices = irChoices_[j];
    policy.vectors.push_back(std::move(alpha));
  }
  return policy;
}

void remapLowerCache(LowerCache& cache, const std::vector<int64_t>& map, const std::vector<uint32_t>& keptBefore) {
  if (cache.checked == 0) return;
  if (cache.best < map.size() && map[cache.best] >= 0) {
    cache.best = static_cast<uint32_t>(map[cache.best]);
    cache.checked = keptBefore[std::min<size_t>(cache.checked, keptBefore.size() - 1)];
  } else {
    cache = LowerCache{};
  }
}

}  // namespace semap::sarsop
