#include "lower_bound.hpp"

#include <algorithm>
#include <cstring>

#include "semap/core/simd.hpp"

namespace semap::sarsop {

void LowerBound::grow() {
  // Rows a power of two of bytes apart would all fall into the same cache
  // sets, and an evaluation reads a few dozen rows side by side: one cache
  // line more keeps them apart.
  const size_t newCapacity = std::max<size_t>(16, capacity_ * 2) + 8;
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

namespace {

// The tile loop has an AVX2 and a baseline clone (semap/core/simd.hpp): the
// same sums to the bit in both.

// Every value is summed over the support in its order, four states at a time,
// v = (((0 + g_0) + g_1) + ...), g = m0 a(s0) + m1 a(s1) + m2 a(s2) + m3 a(s3):
// the one summation of every evaluation, vectorised or not, so all of them
// agree to the bit. Eight vectors at a time, their partial sums in registers
// (four doubles a packet: one AVX2 register, two SSE2 ones); the maximum on
// the fly, the first index on ties.
SEMAP_SIMD_CLONES
void scanTiles(const double* base, size_t stride, const int* index, const double* mass, size_t support, size_t from,
               size_t to, double& bestValue, uint32_t& best) {
  typedef double Packet4 __attribute__((vector_size(4 * sizeof(double))));
  auto take = [&](double v, size_t j) {
    if (v > bestValue) {
      bestValue = v;
      best = static_cast<uint32_t>(j);
    }
  };
  constexpr size_t W = 8;
  size_t j0 = from;
  for (; j0 + W <= to; j0 += W) {
    Packet4 a0{}, a1{};
    size_t k = 0;
    for (; k + 4 <= support; k += 4) {
      const Packet4 m0 = Packet4{mass[k], mass[k], mass[k], mass[k]};
      const Packet4 m1 = Packet4{mass[k + 1], mass[k + 1], mass[k + 1], mass[k + 1]};
      const Packet4 m2 = Packet4{mass[k + 2], mass[k + 2], mass[k + 2], mass[k + 2]};
      const Packet4 m3 = Packet4{mass[k + 3], mass[k + 3], mass[k + 3], mass[k + 3]};
      const double* r0 = base + static_cast<size_t>(index[k]) * stride + j0;
      const double* r1 = base + static_cast<size_t>(index[k + 1]) * stride + j0;
      const double* r2 = base + static_cast<size_t>(index[k + 2]) * stride + j0;
      const double* r3 = base + static_cast<size_t>(index[k + 3]) * stride + j0;
      Packet4 x0, x1, x2, x3, y0, y1, y2, y3;
      std::memcpy(&x0, r0, sizeof x0);
      std::memcpy(&x1, r1, sizeof x1);
      std::memcpy(&x2, r2, sizeof x2);
      std::memcpy(&x3, r3, sizeof x3);
      std::memcpy(&y0, r0 + 4, sizeof y0);
      std::memcpy(&y1, r1 + 4, sizeof y1);
      std::memcpy(&y2, r2 + 4, sizeof y2);
      std::memcpy(&y3, r3 + 4, sizeof y3);
      a0 += m0 * x0 + m1 * x1 + m2 * x2 + m3 * x3;
      a1 += m0 * y0 + m1 * y1 + m2 * y2 + m3 * y3;
    }
    for (; k < support; ++k) {
      const Packet4 m = Packet4{mass[k], mass[k], mass[k], mass[k]};
      const double* r = base + static_cast<size_t>(index[k]) * stride + j0;
      Packet4 x, y;
      std::memcpy(&x, r, sizeof x);
      std::memcpy(&y, r + 4, sizeof y);
      a0 += m * x;
      a1 += m * y;
    }
    // most tiles hold nothing above the best so far (the scan's own test)
    const Packet4 b = Packet4{bestValue, bestValue, bestValue, bestValue};
    const auto above = (a0 > b) | (a1 > b);
    if (!(above[0] | above[1] | above[2] | above[3])) continue;
    double acc[W];
    std::memcpy(acc, &a0, sizeof a0);
    std::memcpy(acc + 4, &a1, sizeof a1);
    for (size_t t = 0; t < W; ++t) take(acc[t], j0 + t);
  }
  for (size_t j = j0; j < to; ++j) {
    double v = 0;
    size_t k = 0;
    for (; k + 4 <= support; k += 4)
      v += mass[k] * base[static_cast<size_t>(index[k]) * stride + j] +
           mass[k + 1] * base[static_cast<size_t>(index[k + 1]) * stride + j] +
           mass[k + 2] * base[static_cast<size_t>(index[k + 2]) * stride + j] +
           mass[k + 3] * base[static_cast<size_t>(index[k + 3]) * stride + j];
    for (; k < support; ++k) v += mass[k] * base[static_cast<size_t>(index[k]) * stride + j];
    take(v, j);
  }
}

}  // namespace

void LowerBound::scan(const SparseBelief& b, size_t from, size_t to, LowerCache& cache) const {
  scanTiles(data_.data(), capacity_, b.index.data(), b.mass.data(), b.index.size(), from, to, cache.value, cache.best);
}

double LowerBound::evaluate(const SparseBelief& b, LowerCache& cache) const {
  const size_t n = actions_.size();
  if (cache.checked >= n) return cache.value;
  scan(b, cache.checked, n, cache);
  cache.checked = static_cast<uint32_t>(n);
  return cache.value;
}

void LowerBound::evaluate(const SparseBelief* const* beliefs, LowerCache* const* caches, size_t count) const {
  // a block's rows for a support of a few dozen states stay in L2 while every
  // belief of the batch reads them
  constexpr size_t kBlock = 1024;
  const size_t n = actions_.size();
  size_t from = n;
  for (size_t i = 0; i < count; ++i) from = std::min<size_t>(from, caches[i]->checked);
  for (size_t j0 = from; j0 < n; j0 += kBlock) {
    const size_t j1 = std::min(n, j0 + kBlock);
    for (size_t i = 0; i < count; ++i) {
      const size_t start = std::max<size_t>(j0, caches[i]->checked);
      if (start < j1) scan(*beliefs[i], start, j1, *caches[i]);
    }
  }
  for (size_t i = 0; i < count; ++i) caches[i]->checked = std::max(caches[i]->checked, static_cast<uint32_t>(n));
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
