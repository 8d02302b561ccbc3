#pragma once
// SARSOP's lower bound: a set Gamma of alpha vectors, V(b) = max_alpha alpha.b.
//
// The vectors are packed column-wise into one |S| x capacity row-major array,
// so the values of a run of vectors at a sparse belief are one contiguous pass
// per state of the belief's support, and a backup reads each state's entries of
// all successor vectors from one row. Vectors are only appended between
// prunes, which lets every belief keep an incremental cache: the vectors it has
// already been compared with never need to be read again.

#include <cstdint>
#include <limits>
#include <vector>

#include "semap/pomdp/backup.hpp"
#include "semap/pomdp/policy.hpp"

namespace semap::sarsop {

using pomdp::SparseBelief;
using pomdp::Vector;

/// What a belief remembers about Gamma: its value, the vector achieving it and
/// how many vectors (a prefix of the store) it has been compared with.
struct LowerCache {
  double value = -std::numeric_limits<double>::infinity();
  uint32_t best = 0;
  uint32_t checked = 0;
};

/// The alpha-vector store.
class LowerBound {
 public:
  explicit LowerBound(int numStates = 0) : numStates_(numStates) {}

  int numStates() const { return numStates_; }
  size_t size() const { return actions_.size(); }

  /// Appends a vector (its action, IR choices and the tree node it was backed
  /// up at, -1 if none); returns its index.
  uint32_t add(const Vector& values, int action, const std::vector<int>& irChoices, int witness);

  /// Brings `cache` up to date with the vectors added since it was last used
  /// and returns V(b). Thread-safe for distinct caches (no writes to the store).
  double evaluate(const SparseBelief& b, LowerCache& cache) const;
  /// evaluate() for many beliefs at once, with the same results to the bit:
  /// Gamma is read in blocks of columns, each block once for all of them
  /// while it is in cache, instead of once per belief (the store is many
  /// megabytes, and a node's expansion reads it for each of its |A||O|
  /// children). Thread-safe for distinct caches.
  void evaluate(const SparseBelief* const* beliefs, LowerCache* const* caches, size_t count) const;
  /// alpha_j . b.
  double dot(uint32_t j, const SparseBelief& b) const;
  /// alpha_j(s).
  double at(int s, uint32_t j) const { return data_[static_cast<size_t>(s) * capacity_ + j]; }
  /// Pointer to state s's row: entry j is alpha_j(s).
  const double* row(int s) const { return data_.data() + static_cast<size_t>(s) * capacity_; }
  /// Copies alpha_j into `out` (size |S|).
  void copyVector(uint32_t j, Vector& out) const;

  int action(uint32_t j) const { return actions_[j]; }
  const std::vector<int>& irChoices(uint32_t j) const { return irChoices_[j]; }
  int witness(uint32_t j) const { return witness_[j]; }

  /// Keeps only the vectors with keep[j] true, in order; returns the map from
  /// old to new index (-1 for removed), so callers can remap their caches.
  std::vector<int64_t> compact(const std::vector<char>& keep);

  /// The vectors as the kernel's policy type.
  pomdp::Policy toPolicy() const;

 private:
  void grow();
  /// Raises `cache` to the best of alpha_j . b over j in [from, to), the
  /// first index on ties (the one summation order of every evaluation, so
  /// that batched and single ones agree to the bit).
  void scan(const SparseBelief& b, size_t from, size_t to, LowerCache& cache) const;

  int numStates_;
  size_t capacity_ = 0;
  std::vector<double> data_;  // numStates_ x capacity_, row-major
  std::vector<int> actions_;
  std::vector<std::vector<int>> irChoices_;
  std::vector<int> witness_;
};

/// Remaps a cache after LowerBound::compact: a cache whose best vector went
/// is reset so its next evaluation rescans everything.
void remapLowerCache(LowerCache& cache, const std::vector<int64_t>& map, const std::vector<uint32_t>& keptBefore);

}  // namespace semap::sarsop
