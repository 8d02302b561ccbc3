#pragma once
// Selective deep sampling (Kurniawati, Hsu & Lee 2008, Sec. III-B): beliefs
// are grouped into cells by their initial upper-bound value and their entropy;
// a cell's mean lower-bound value predicts V*(b) for a belief falling in it.
// Sampling goes on below a node whose local gap is already small when the
// prediction says the optimal value there exceeds the target L, i.e. when
// deeper sampling may still raise the root's lower bound.

#include <optional>
#include <vector>

#include "belief_tree.hpp"

namespace semap::sarsop {

/// The two-dimensional bins of selective deep sampling.
class DeepSamplingBins {
 public:
  /// `bins` per dimension (0 turns prediction off); upper-bound values are
  /// binned over [valueMin, valueMax], entropies over [0, maxEntropy].
  void configure(int bins, double valueMin, double valueMax, double maxEntropy);
  bool enabled() const { return bins_ > 0; }

  /// Puts the node in the cell of its (current, i.e. initial) upper bound and
  /// entropy, reporting `lower` as its value.
  void insert(BeliefNode& node, double upper, double lower);
  /// Reports the node's new lower-bound value to its cell.
  void update(BeliefNode& node, double lower);
  /// The cell's mean lower-bound value over the other nodes in it; nullopt when
  /// the node is not binned or alone in its cell.
  std::optional<double> predict(const BeliefNode& node) const;

 private:
  int bins_ = 0;
  double valueMin_ = 0, valueWidth_ = 1, entropyWidth_ = 1;
  std::vector<double> sum_;
  std::vector<int> count_;
};

}  // namespace semap::sarsop
