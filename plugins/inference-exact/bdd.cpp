#include "bdd.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "semap/core/error.hpp"

namespace semap::inference {

Scaled Scaled::of(double x) {
  if (x == 0) return zero();
  int e = 0;
  const double m = std::frexp(x, &e);
  return {m, e};
}

double Scaled::value() const {
  if (m == 0) return 0;
  if (e < -2000) return 0;
  if (e > 2000) return HUGE_VAL;
  return std::ldexp(m, static_cast<int>(e));
}

double Scaled::logValue() const {
  if (m == 0) return -HUGE_VAL;
  return std::log(m) + static_cast<double>(e) * 0.69314718055994530942;
}

namespace {
inline double shifted(double m, int64_t by) {
  // m * 2^by for by <= 0; anything below the double range is negligible
  if (by < -1100) return 0;
  return std::ldexp(m, static_cast<int>(by));
}
}  // namespace

Scaled weightedSum(double a, const Scaled& x, double b, const Scaled& y) {
  const bool xz = x.m == 0 || a == 0;
  const bool yz = y.m == 0 || b == 0;
  if (xz && yz) return Scaled::zero();
  int64_t e;
  double m;
  if (xz) {
    e = y.e;
    m = b * y.m;
  } else if (yz) {
    e = x.e;
    m = a * x.m;
  } else {
    e = std::max(x.e, y.e);
    m = a * shifted(x.m, x.e - e) + b * shifted(y.m, y.e - e);
  }
  if (m == 0) return Scaled::zero();
  int de = 0;
  m = std::frexp(m, &de);
  return {m, e + de};
}

Scaled product(const Scaled& x, const Scaled& y) {
  if (x.m == 0 || y.m == 0) return Scaled::zero();
  int de = 0;
  const double m = std::frexp(x.m * y.m, &de);  // in [0.25, 1): never underflows
  return {m, x.e + y.e + de};
}

double ratio(const Scaled& x, const Scaled& y) {
  if (x.m == 0) return 0;
  const int64_t d = x.e - y.e;
  if (d < -2000) return 0;
  if (d > 2000) return HUGE_VAL;
  return std::ldexp(x.m / y.m, static_cast<int>(d));
}

Bdd::Bdd(uint32_t levels, size_t maxNodes) : levels_(levels), maxNodes_(std::max<size_t>(maxNodes, 16)) {
  nodes_.reserve(1024);
  nodes_.push_back(Node{kTerminalLevel, kTrue, kTrue});
  unique_.assign(1024, 0);
  uniqueMask_ = unique_.size() - 1;
  cache_.assign(1u << 12, CacheEntry{});
  cacheMask_ = cache_.size() - 1;
}

size_t Bdd::hashNode(uint32_t level, Ref hi, Ref lo) {
  uint64_t h = (static_cast<uint64_t>(hi) << 32) ^ lo;
  h ^= static_cast<uint64_t>(level) * 0x9E3779B97F4A7C15ull;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return static_cast<size_t>(h);
}

void Bdd::growUnique() {
  std::vector<uint32_t> table(unique_.size() * 2, 0);
  const size_t mask = table.size() - 1;
  for (uint32_t idx : unique_) {
    if (!idx) continue;
    const Node& n = nodes_[idx];
    size_t h = hashNode(n.level, n.hi, n.lo) & mask;
    while (table[h]) h = (h + 1) & mask;
    table[h] = idx;
  }
  unique_.swap(table);
  uniqueMask_ = mask;
}

void Bdd::growCache() {
  // keep the entries: rehash them into the larger table
  std::vector<CacheEntry> old(cache_.size() * 2, CacheEntry{});
  old.swap(cache_);
  cacheMask_ = cache_.size() - 1;
  for (const CacheEntry& c : old)
    if (c.f != 0xFFFFFFFFu) cache_[cacheSlot(c.f, c.g)] = c;
  cacheInserts_ = 0;
}

Bdd::Ref Bdd::make(uint32_t level, Ref hi, Ref lo) {
  if (hi == lo) return hi;
  Ref comp = hi & 1u;
  hi ^= comp;
  lo ^= comp;
  size_t h = hashNode(level, hi, lo) & uniqueMask_;
  while (uint32_t idx = unique_[h]) {
    const Node& n = nodes_[idx];
    if (n.level == level && n.hi == hi && n.lo == lo) return (idx << 1) | comp;
    h = (h + 1) & uniqueMask_;
  }
  if (nodes_.size() >= maxNodes_)
    throw ModelError("exact inference: the BDD grew past max_nodes = " + std::to_string(maxNodes_) +
                     " nodes; raise max_nodes or try another variable order (order = topdown|force|groups|dfs|index)");
  const auto idx = static_cast<uint32_t>(nodes_.size());
  nodes_.push_back(Node{level, hi, lo});
  unique_[h] = idx;
  if (nodes_.size() * 2 > unique_.size()) growUnique();
  if (nodes_.size() > cache_.size() && cache_.size() < kMaxCache) growCache();
  return (idx << 1) | comp;
}

Bdd::Ref Bdd::variable(uint32_t level) { return make(level, kTrue, kFalse); }

Bdd::Ref Bdd::conj(Ref f, Ref g) { return conjRec(f, g); }

Bdd::Ref Bdd::conjRec(Ref f, Ref g) {
  if (f == kFalse || g == kFalse) return kFalse;
  if (f == kTrue) return g;
  if (g == kTrue || f == g) return f;
  if (f == negate(g)) return kFalse;
  if (f > g) std::swap(f, g);
  const size_t slot = cacheSlot(f, g);
  {
    const CacheEntry& c = cache_[slot];
    if (c.f == f && c.g == g) return c.r;
  }
  const Node& nf = nodes_[f >> 1];
  const Node& ng = nodes_[g >> 1];
  const uint32_t lf = nf.level, lg = ng.level;
  const uint32_t top = std::min(lf, lg);
  const Ref cf = f & 1u, cg = g & 1u;
  Ref f1 = f, f0 = f, g1 = g, g0 = g;
  if (lf == top) {
    f1 = nf.hi ^ cf;
    f0 = nf.lo ^ cf;
  }
  if (lg == top) {
    g1 = ng.hi ^ cg;
    g0 = ng.lo ^ cg;
  }
  const Ref hi = conjRec(f1, g1);
  const Ref lo = conjRec(f0, g0);
  const Ref r = make(top, hi, lo);
  // the cache may have grown (and been cleared) below: recompute the slot
  cache_[cacheSlot(f, g)] = CacheEntry{f, g, r};
  // a cache much smaller than the work makes the lossy cache forget results
  // it needs again (exponential recomputation): grow it with the work done
  if (++cacheInserts_ > 2 * cache_.size() && cache_.size() < kMaxCache) growCache();
  return r;
}

Bdd::Ref Bdd::conjAll(std::vector<Ref> fs) {
  if (fs.empty()) return kTrue;
  while (fs.size() > 1) {
    std::vector<Ref> next;
    next.reserve((fs.size() + 1) / 2);
    for (size_t i = 0; i + 1 < fs.size(); i += 2) {
      const Ref r = conj(fs[i], fs[i + 1]);
      if (r == kFalse) return kFalse;
      next.push_back(r);
    }
    if (fs.size() % 2) next.push_back(fs.back());
    fs.swap(next);
  }
  return fs.front();
}

Bdd::Ref Bdd::disjAll(std::vector<Ref> fs) {
  for (Ref& f : fs) f = negate(f);
  return negate(conjAll(std::move(fs)));
}

std::vector<uint32_t> Bdd::sweepOf(const std::vector<Ref>& roots) const {
  std::vector<char> mark(nodes_.size(), 0);
  std::vector<uint32_t> stack;
  for (Ref r : roots) {
    const uint32_t idx = r >> 1;
    if (idx && !mark[idx]) {
      mark[idx] = 1;
      stack.push_back(idx);
    }
  }
  std::vector<uint32_t> out;
  while (!stack.empty()) {
    const uint32_t idx = stack.back();
    stack.pop_back();
    out.push_back(idx);
    const Node& n = nodes_[idx];
    for (Ref c : {n.hi, n.lo}) {
      const uint32_t ci = c >> 1;
      if (ci && !mark[ci]) {
        mark[ci] = 1;
        stack.push_back(ci);
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

size_t Bdd::countNodes(const std::vector<Ref>& roots) const { return sweepOf(roots).size() + 1; }

void Bdd::evaluate(const std::vector<uint32_t>& sweep, const std::vector<double>& pTrue,
                   const std::vector<double>& pFalse, std::vector<Scaled>& pos, std::vector<Scaled>& neg) const {
  if (pos.size() < nodes_.size()) pos.resize(nodes_.size());
  if (neg.size() < nodes_.size()) neg.resize(nodes_.size());
  pos[0] = Scaled::one();
  neg[0] = Scaled::zero();
  for (uint32_t idx : sweep) {
    const Node& n = nodes_[idx];
    const double a = pTrue[n.level], b = pFalse[n.level];
    const uint32_t hi = n.hi >> 1, lo = n.lo >> 1;
    // hi is never complemented
    if (n.lo & 1u) {
      pos[idx] = weightedSum(a, pos[hi], b, neg[lo]);
      neg[idx] = weightedSum(a, neg[hi], b, pos[lo]);
    } else {
      pos[idx] = weightedSum(a, pos[hi], b, pos[lo]);
      neg[idx] = weightedSum(a, neg[hi], b, neg[lo]);
    }
  }
}

void Bdd::compact(std::vector<Ref*> roots) {
  std::vector<Ref> rootValues;
  rootValues.reserve(roots.size());
  for (Ref* r : roots) rootValues.push_back(*r);
  const std::vector<uint32_t> keep = sweepOf(rootValues);
  std::vector<uint32_t> remap(nodes_.size(), 0);
  std::vector<Node> fresh;
  fresh.reserve(keep.size() + 1);
  fresh.push_back(nodes_[0]);
  for (uint32_t idx : keep) {
    const Node& n = nodes_[idx];
    const Ref hi = (remap[n.hi >> 1] << 1) | (n.hi & 1u);
    const Ref lo = (remap[n.lo >> 1] << 1) | (n.lo & 1u);
    remap[idx] = static_cast<uint32_t>(fresh.size());
    fresh.push_back(Node{n.level, hi, lo});
  }
  nodes_.swap(fresh);
  size_t cap = 1024;
  while (cap < nodes_.size() * 2) cap *= 2;
  unique_.assign(cap, 0);
  uniqueMask_ = cap - 1;
  for (uint32_t idx = 1; idx < nodes_.size(); ++idx) {
    const Node& n = nodes_[idx];
    size_t h = hashNode(n.level, n.hi, n.lo) & uniqueMask_;
    while (unique_[h]) h = (h + 1) & uniqueMask_;
    unique_[h] = idx;
  }
  std::fill(cache_.begin(), cache_.end(), CacheEntry{});
  for (Ref* r : roots) *r = (remap[*r >> 1] << 1) | (*r & 1u);
}

}  // namespace semap::inference
