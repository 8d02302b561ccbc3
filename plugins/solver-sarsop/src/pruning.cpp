// Pruning (Kurniawati, Hsu & Lee 2008, Sec. III-C). Sub-optimal action
// branches are cut during backups (sarsop_engine.cpp); here the lower bound is
// pruned to the vectors that matter on the part of the tree an optimal policy
// can still reach:
//  - the vector best at some reachable belief is kept (the bound there, and at
//    the root, never drops);
//  - a vector best nowhere is kept only if it may win within the
//    delta-neighbourhood (L1) of the belief it was backed up at: for
//    b' = b + d, |d|_1 <= delta, (alpha - alpha*).b' <= (alpha - alpha*).b +
//    delta/2 (max(alpha - alpha*) - min(alpha - alpha*)), so a vector whose
//    loss at b exceeds that cannot win anywhere in the neighbourhood;
//  - among the kept, vectors pointwise dominated by another go.
// Pruning runs only when |Gamma| grew by options.pruneGrowth since the last.

#include <algorithm>
#include <cmath>

#include "sarsop_engine.hpp"
#include "semap/core/parallel.hpp"

namespace semap::sarsop {

void SarsopEngine::prune() {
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

  // every reachable belief's best vector, brought up to date (independent per belief)
  auto refresh = [&](size_t k) {
    BeliefNode& node = tree_.node(order[k]);
    lower_.evaluate(node.belief, node.lower);
  };
  size_t work = 0;
  for (int i : order) work += tree_.node(i).belief.size();
  work *= std::max<size_t>(1, n - sizeAtLastPrune_);
  if (useParallel(work))
    parallel::forEach(0, order.size(), refresh);
  else
    for (size_t k = 0; k < order.size(); ++k) refresh(k);
  std::vector<char> keep(n, 0);
  for (int i : order) {
    BeliefNode& node = tree_.node(i);
    bins_.update(node, node.lower.value);
    keep[node.lower.best] = 1;
  }

  // delta-neighbourhood test at each vector's own belief
  const int S = lower_.numStates();
  const double delta = options_.delta;
  if (delta > 0) {
    for (uint32_t j = 0; j < n; ++j) {
      if (keep[j]) continue;
      const int w = lower_.witness(j);
      if (w < 0 || !reachable[static_cast<size_t>(w)]) continue;
      const BeliefNode& node = tree_.node(w);
      const uint32_t star = node.lower.best;
      const double loss = node.lower.value - lower_.dot(j, node.belief);
      double hi = -std::numeric_limits<double>::infinity(), lo = std::numeric_limits<double>::infinity();
      for (int s = 0; s < S; ++s) {
        const double d = lower_.at(s, j) - lower_.at(s, star);
        hi = std::max(hi, d);
        lo = std::min(lo, d);
      }
      if (loss <= 0.5 * delta * (hi - lo)) keep[j] = 1;
    }
  }

  // pointwise dominance of the kept vectors, each new one against all others
  std::vector<uint32_t> kept;
  for (uint32_t j = 0; j < n; ++j)
    if (keep[j]) kept.push_back(j);
  auto dominatedBy = [&](uint32_t a, uint32_t b) {  // alpha_a <= alpha_b everywhere
    for (int s = 0; s < S; ++s)
      if (lower_.at(s, a) > lower_.at(s, b) + 1e-12) return false;
    return true;
  };
  for (uint32_t a : kept) {
    if (a < sizeAtLastPrune_ || !keep[a]) continue;
    for (uint32_t b : kept) {
      if (a == b || !keep[b]) continue;
      if (dominatedBy(a, b)) {
        keep[a] = 0;
        break;
      }
      if (dominatedBy(b, a)) keep[b] = 0;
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
