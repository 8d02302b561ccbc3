// Pruning (Kurniawati, Hsu & Lee 2008, Sec. III-C). Sub-optimal action
// branches are cut during backups (sarsop_engine.cpp); here the lower bound is
// pruned to the vectors that matter on the part of the tree an optimal policy
// can still reach:
//  - the vector best at some reachable belief is kept (the bound there, and at
//    the root, never drops); only sampled beliefs are re-read for this, leaves
//    keep the vector they last found best;
//  - a vector best nowhere is kept only if it may win within the
//    delta-neighbourhood (L1) of the belief it was backed up at, and no later
//    backup at that belief superseded it: for
//    b' = b + d, |d|_1 <= delta, (alpha - alpha*).b' <= (alpha - alpha*).b +
//    delta/2 (max(alpha - alpha*) - min(alpha - alpha*)), so a vector whose
//    loss at b exceeds that cannot win anywhere in the neighbourhood;
//  - among the kept, vectors pointwise dominated by another go (when the
//    check fits a budget of comparisons: on large models it rarely pays).
// Pruning runs only when |Gamma| grew by options.pruneGrowth since the last.

#include <algorithm>
#include <cmath>

#include "sarsop_engine.hpp"
#include "semap/core/parallel.hpp"

namespace semap::sarsop {

namespace {
// Most state-by-vector comparisons one prune spends on pointwise dominance.
constexpr double kPointwiseBudget = 2e7;
}  // namespace

void SarsopEngine::prune(const pomdp::Stopwatch& clock, double timeLimit) {
  ++stats_.prunes;
  const size_t n = lower_.size();
  // the beliefs reachable through branches that are not pruned
  std::vector<char> reachable(tree_.size(), 0);
  std::vector<int> order;
  order.push_back(root_);
  reachable[static_cast<size_t>(root_)] = 1;
  for (size_t k = 0; k < order.size(); ++k) {
    const int i = order[k];
    if (!tree_.node(i).expanded()) continue;
    for (int a = 0; a < tree_.numActions(); ++a) {
      const ActionBranch& br = tree_.branch(i, a);
      if (br.pruned) continue;
      for (const ObservationEdge* e = tree_.edgesBegin(br); e != tree_.edgesEnd(br); ++e) {
        if (!reachable[static_cast<size_t>(e->child)]) {
          reachable[static_cast<size_t>(e->child)] = 1;
          order.push_back(e->child);
        }
      }
    }
  }

  // the sampled (expanded) reachable beliefs are brought up to date; the far
  // more numerous leaves keep the vector they last found best (read again at
  // their parent's next backup), which keeps a prune's cost to a pass over the
  // sampled beliefs while the leaves' values, which backups read, stay put
  std::vector<char> keep(n, 0);
  std::vector<int> sampled;
  for (int i : order) {
    const BeliefNode& node = tree_.node(i);
    if (node.expanded())
      sampled.push_back(i);
    else if (node.lower.checked > 0)
      keep[node.lower.best] = 1;
  }
  order.swap(sampled);
  // every such belief's best vector, brought up to date (independent per belief)
  size_t work = 0;
  for (int i : order) work += tree_.node(i).belief.size();
  work *= std::max<size_t>(1, n - sizeAtLastPrune_);
  lowerBatch(order, useParallel(work));
  for (int i : order) {
    BeliefNode& node = tree_.node(i);
    bins_.update(node, node.lower.value);
    keep[node.lower.best] = 1;
  }

  // delta-neighbourhood test at each vector's own belief; states outer so the
  // store is read row by row
  const int S = lower_.numStates();
  const double delta = options_.delta;
  if (delta > 0) {
    std::vector<uint32_t> candidate, star;
    std::vector<double> loss, hi, lo;
    for (uint32_t j = 0; j < n; ++j) {
      if (keep[j]) continue;
      const int w = lower_.witness(j);
      if (w < 0 || !reachable[static_cast<size_t>(w)]) continue;
      const BeliefNode& node = tree_.node(w);
      // Superseded: a later backup at the same belief gave the vector that
      // is best there now. Successive backups at one belief differ by a
      // hair, and on POMDP-IR rooms, whose values span tens, the test below
      // kept each of them for its neighbourhood: tens of thousands of
      // vectors on a 54-state room. Dropping them keeps the bounds (the
      // benchmarks agree to 3 digits) with 2-5x fewer vectors.
      if (lower_.witness(node.lower.best) == w) continue;
      candidate.push_back(j);
      star.push_back(node.lower.best);
      loss.push_back(node.lower.value - lower_.dot(j, node.belief));
    }
    hi.assign(candidate.size(), -std::numeric_limits<double>::infinity());
    lo.assign(candidate.size(), std::numeric_limits<double>::infinity());
    for (int s = 0; s < S; ++s) {
      const double* row = lower_.row(s);
      for (size_t c = 0; c < candidate.size(); ++c) {
        const double d = row[candidate[c]] - row[star[c]];
        hi[c] = std::max(hi[c], d);
        lo[c] = std::min(lo[c], d);
      }
    }
    for (size_t c = 0; c < candidate.size(); ++c)
      if (loss[c] <= 0.5 * delta * (hi[c] - lo[c])) keep[candidate[c]] = 1;
  }

  // pointwise dominance of the kept vectors, each new one against all others
  // at once: per state one contiguous pass over the row, flags for "a <= b
  // so far" and "b <= a so far", stopping when every flag has fallen
  std::vector<uint32_t> kept;
  for (uint32_t j = 0; j < n; ++j)
    if (keep[j]) kept.push_back(j);
  std::vector<char> below(kept.size()), above(kept.size());
  // on large models whose vectors agree on many states the pass rarely stops
  // early and costs more than the few vectors it removes: skip it beyond a budget
  const double newVectors = static_cast<double>(n - std::min(n, sizeAtLastPrune_));
  const bool affordable = newVectors * static_cast<double>(kept.size()) * S <= kPointwiseBudget;
  for (uint32_t a : affordable ? kept : std::vector<uint32_t>{}) {
    if (clock.seconds() >= timeLimit) break;  // a partial check is still a valid prune
    if (a < sizeAtLastPrune_ || !keep[a]) continue;
    for (size_t c = 0; c < kept.size(); ++c) below[c] = above[c] = static_cast<char>(kept[c] != a && keep[kept[c]]);
    for (int s = 0; s < S; ++s) {
      const double* row = lower_.row(s);
      const double va = row[a];
      char any = 0;
      for (size_t c = 0; c < kept.size(); ++c) {
        const double vb = row[kept[c]];
        // equal within 1e-12, relative below 1 (absolute, that was a tenth of
        // values of 1e-11, audit P)
        const double tie = 1e-12 * std::min(1.0, std::max(std::abs(va), std::abs(vb)));
        below[c] &= static_cast<char>(va <= vb + tie);  // alpha_a <= alpha_b so far
        above[c] &= static_cast<char>(vb <= va + tie);  // alpha_b <= alpha_a so far
        any |= below[c] | above[c];
      }
      if (!any) break;
    }
    for (size_t c = 0; c < kept.size(); ++c) {
      const uint32_t b = kept[c];
      if (b == a || !keep[b]) continue;
      if (below[c]) {
        keep[a] = 0;  // dominated (or equal): b stays
        break;
      }
      if (above[c]) keep[b] = 0;
    }
  }
  // a reachable belief's best vector goes only for one at least as good everywhere

  std::vector<uint32_t> keptBefore(n + 1, 0);
  size_t count = 0;
  for (size_t j = 0; j < n; ++j) {
    keptBefore[j] = static_cast<uint32_t>(count);
    if (keep[j]) ++count;
  }
  keptBefore[n] = static_cast<uint32_t>(count);
  stats_.prunedVectors += static_cast<int64_t>(n - count);
  if (count < n) {
    const std::vector<int64_t> map = lower_.compact(keep);
    // a belief whose best vector went rescans Gamma on its next read (every
    // read goes through LowerBound::evaluate)
    for (size_t i = 0; i < tree_.size(); ++i) remapLowerCache(tree_.node(static_cast<int>(i)).lower, map, keptBefore);
  }
  sizeAtLastPrune_ = lower_.size();
}

void SarsopEngine::compactUpperBound() {
  std::vector<uint32_t> keptBefore;
  const std::vector<int64_t> map = upper_.compact(keptBefore);
  for (size_t i = 0; i < tree_.size(); ++i) {
    BeliefNode& node = tree_.node(static_cast<int>(i));
    remapUpperCache(node.upper, keptBefore);
    if (node.upperPoint >= 0) node.upperPoint = map[static_cast<size_t>(node.upperPoint)];
  }
}

}  // namespace semap::sarsop
