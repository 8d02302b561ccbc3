#include "sampling.hpp"

#include <algorithm>
#include <cmath>

#include "sarsop_engine.hpp"

namespace semap::sarsop {

// ---- selective deep sampling bins -------------------------------------------

void DeepSamplingBins::configure(int bins, double valueMin, double valueMax, double maxEntropy) {
  bins_ = std::max(0, bins);
  valueMin_ = valueMin;
  const double span = valueMax - valueMin;
  valueWidth_ = span > 0 ? span / std::max(1, bins_) : 1.0;  // any width when every value is one
  entropyWidth_ = std::max(1e-12, maxEntropy / std::max(1, bins_));
  sum_.assign(static_cast<size_t>(bins_) * bins_, 0.0);
  count_.assign(static_cast<size_t>(bins_) * bins_, 0);
}

void DeepSamplingBins::insert(BeliefNode& node, double upper, double lower) {
  if (!enabled() || node.bin >= 0) return;
  auto clampBin = [this](double x) { return std::min(bins_ - 1, std::max(0, static_cast<int>(std::floor(x)))); };
  const int v = clampBin((upper - valueMin_) / valueWidth_);
  const int e = clampBin(node.entropy / entropyWidth_);
  node.bin = v * bins_ + e;
  node.binnedLower = lower;
  sum_[static_cast<size_t>(node.bin)] += lower;
  ++count_[static_cast<size_t>(node.bin)];
}

void DeepSamplingBins::update(BeliefNode& node, double lower) {
  if (node.bin < 0) return;
  sum_[static_cast<size_t>(node.bin)] += lower - node.binnedLower;
  node.binnedLower = lower;
}

std::optional<double> DeepSamplingBins::predict(const BeliefNode& node) const {
  if (node.bin < 0) return std::nullopt;
  const int n = count_[static_cast<size_t>(node.bin)];
  if (n < 2) return std::nullopt;
  return (sum_[static_cast<size_t>(node.bin)] - node.binnedLower) / (n - 1);
}

// ---- trials -------------------------------------------------------------------

void SarsopEngine::trial(const pomdp::Stopwatch& clock, double timeLimit) {
  const double g = context_.discount();
  const double rootLower = refreshLower(root_), rootUpper = refreshUpper(root_);
  const double eps = options_.kappa * (rootUpper - rootLower);
  double targetLower = rootLower, targetUpper = rootLower + eps;
  double scale = 1.0;  // gamma^-t
  path_.clear();
  path_.push_back(root_);
  int node = root_;
  for (int depth = 0;; ++depth) {
    if (!tree_.node(node).expanded()) expand(node);
    // the branch bounds as of the last backup or expansion: the children's
    // bounds may have tightened since, which only makes them conservative
    const int A = tree_.numActions();
    int bestUpper = -1;
    double qLowerMax = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < A; ++a) {
      const ActionBranch& br = tree_.branch(node, a);
      qLowerMax = std::max(qLowerMax, br.qLower);
      if (br.pruned) continue;
      if (bestUpper < 0 || br.qUpper > tree_.branch(node, bestUpper).qUpper) bestUpper = a;
    }
    if (bestUpper < 0) break;
    const double lowerTarget = std::max(targetLower, qLowerMax);
    const double upperTarget = std::max(targetUpper, qLowerMax + eps * scale);
    const ActionBranch br = tree_.branch(node, bestUpper);
    const ObservationEdge* first = tree_.edgesBegin(br);
    const ObservationEdge* last = tree_.edgesEnd(br);
    if (first == last) break;
    if (selfLoop(node, br)) break;  // its value here is exact: nothing below to learn
    // the observation whose child has the largest weighted excess gap
    const double childThreshold = eps * scale / g;
    const ObservationEdge* chosen = nullptr;
    double bestScore = -std::numeric_limits<double>::infinity();
    double sumLower = 0, sumUpper = 0;
    for (const ObservationEdge* e = first; e != last; ++e) {
      const double lo = refreshLower(e->child), up = refreshUpper(e->child);
      sumLower += e->probability * lo;
      sumUpper += e->probability * up;
      const double score = e->probability * (up - lo - childThreshold);
      if (score > bestScore) {
        bestScore = score;
        chosen = e;
      }
    }
    if (chosen == nullptr) break;  // every score NaN: nothing to compare, stop the trial here
    const BeliefNode& here = tree_.node(node);
    const double immediate = br.reward + here.irValue;
    const int child = chosen->child;
    const double p = chosen->probability;
    const double childLower = tree_.node(child).lower.value, childUpper = tree_.node(child).upper.value;
    // targets at the child that would carry the root to its targets
    const double nextLower = ((lowerTarget - immediate) / g - (sumLower - p * childLower)) / p;
    const double nextUpper = ((upperTarget - immediate) / g - (sumUpper - p * childUpper)) / p;
    scale /= g;
    node = child;
    path_.push_back(node);
    stats_.maxTrialDepth = std::max(stats_.maxTrialDepth, depth + 1);

    const double lo = childLower, up = childUpper;
    // nothing left to learn here (relative below 1 too: values of 1e-11
    // are values, audit P)
    if (up - lo <= 1e-12 * std::abs(up)) break;
    const bool upperDone = up <= std::max(nextUpper, lo + eps * scale);
    const std::optional<double> predicted = bins_.predict(tree_.node(node));
    const bool lowerDone = !predicted || *predicted <= nextLower;
    if (upperDone && lowerDone) break;
    if (upperDone) ++stats_.deepSamples;
    if (depth + 1 >= maxDepth_ || clock.seconds() >= timeLimit) break;
    targetLower = nextLower;
    targetUpper = nextUpper;
  }
  for (size_t k = path_.size(); k-- > 0;)
    if (tree_.node(path_[k]).expanded()) backup(path_[k]);
  ++stats_.trials;
}

}  // namespace semap::sarsop
