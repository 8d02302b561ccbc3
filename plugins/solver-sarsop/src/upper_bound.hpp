#pragma once
// SARSOP's upper bound: corner values (one per state, from the fast informed
// bound) plus belief-value points, read by sawtooth interpolation
// (Hauskrecht 2000):
//   V(b) = min( V_c.b , min_i [ V_c.b + phi_i (v_i - V_c.b_i) ] ),
//   phi_i = min_{s in supp(b_i)} b(s) / b_i(s).
// Points are appended; a point that a better one at the same belief replaces
// is marked dead and skipped, and the store is compacted when the dead
// outnumber the living. Beliefs keep incremental caches as for the lower bound:
// every point is a valid bound, so a cached minimum never needs to be raised.
// A point can lower the bound at b only if its support lies in b's (else
// phi = 0), so points are indexed by the first state of their support and an
// evaluation reads only the lists of b's own states.

#include <cstdint>
#include <limits>
#include <vector>

#include "semap/pomdp/backup.hpp"
#include "semap/pomdp/termination.hpp"

namespace semap::sarsop {

using pomdp::SparseBelief;
using pomdp::Vector;

/// What a belief remembers about the upper bound: its value and how many points
/// (a prefix of the store) it has been compared with.
struct UpperCache {
  double value = std::numeric_limits<double>::infinity();
  uint32_t checked = 0;
  bool cornerDone = false;
};

/// How the fast informed bound's value iteration went.
struct FibReport {
  int mdpIterations = 0;
  int fibIterations = 0;
  double residual = 0;  ///< largest change of the last FIB iteration
  bool complete = true; ///< false if it stopped on time before converging
};

/// The fast informed bound (Hauskrecht 2000), started from the MDP bound:
///   Q(s,a) = R(s,a) + g sum_o max_a' sum_s' T(s,a,s') O(s',a,o) Q(s',a').
/// Every iterate is an upper bound (the iteration starts above the fixed point
/// and the operator is monotone), so stopping early on time is safe. With IR
/// factors each state's reward gains every factor's best commit reward there
/// (commit to the true value). Returns Q as |S| x |A|.
/// `stop` (may be empty) is asked after each iteration, as the time limit is.
Eigen::MatrixXd fastInformedBound(const pomdp::BackupContext& context, double tolerance, double timeLimitSeconds,
                                  FibReport* report = nullptr, const std::function<bool()>& stop = {});

/// The sawtooth upper bound.
class UpperBound {
 public:
  UpperBound() = default;
  /// Starts from corner values V_c(s).
  explicit UpperBound(Vector corners)
      : corners_(std::move(corners)), byFirstState_(static_cast<size_t>(corners_.size())) {}

  const Vector& corners() const { return corners_; }
  size_t size() const { return points_.size(); }
  size_t liveSize() const { return points_.size() - dead_; }

  /// Appends the point (b, v) (only if v lies below the corner interpolation at
  /// b); returns its index, or -1 when it would carry no information.
  int64_t add(const SparseBelief& b, double value);
  /// Marks point i dead (its belief got a better point).
  void kill(int64_t i);

  /// Brings `cache` up to date and returns the sawtooth value at b.
  /// Thread-safe for distinct caches.
  double evaluate(const SparseBelief& b, UpperCache& cache) const;

  /// True when dead points outnumber the live ones.
  bool wantsCompaction() const { return dead_ > 64 && dead_ > points_.size() / 2; }
  /// Drops dead points; returns the old->new index map (-1 for dropped) and
  /// the count of kept points before each old index (size n+1), to remap caches.
  std::vector<int64_t> compact(std::vector<uint32_t>& keptBefore);

 private:
  /// One state of a point's support. A point keeps its support ordered by
  /// decreasing mass: the state it weighs most is the likeliest to give the
  /// smallest ratio b(s)/b_i(s), so most points that cannot lower the bound
  /// are told apart after one or two states (the minimum itself does not
  /// depend on the order).
  struct Entry {
    int state;
    double mass;
  };
  struct Point {
    std::vector<Entry> entries;  // by decreasing mass, then increasing state
    int firstState;              // the smallest state of the support (the index's key)
    int topState;                // entries[0], kept here so that most tests read no further
    double topMass;
    double minMass;  // entries.back().mass: tells where the fast test's error bound holds
    double excess;   // v_i - V_c.b_i (< 0)
    bool alive;
  };
  void index(uint32_t i);
  Vector corners_;
  std::vector<Point> points_;
  std::vector<std::vector<uint32_t>> byFirstState_;  ///< per state, increasing indices of the points starting there
  size_t dead_ = 0;
};

/// Remaps a cache after UpperBound::compact.
void remapUpperCache(UpperCache& cache, const std::vector<uint32_t>& keptBefore);

}  // namespace semap::sarsop
