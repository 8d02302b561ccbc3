#pragma once
/// @file A small reduced ordered BDD package with complement edges, built
/// for weighted model counting: a unique table, a lossy computed cache for
/// AND (OR and NOT come free through complement edges), a node limit, and a
/// scaled (mantissa, exponent) evaluation that cannot underflow.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace semap::inference {

/// A probability as mantissa * 2^exponent: no underflow on long chains.
struct Scaled {
  double m = 0;  ///< 0 or in [0.5, 1)
  int64_t e = 0;
  static Scaled one() { return {0.5, 1}; }
  static Scaled zero() { return {0, 0}; }
  /// Scaled form of a plain double >= 0.
  static Scaled of(double x);
  /// The plain double (may underflow to 0 or overflow).
  double value() const;
  /// ln of the number, finite however small it is (-inf for 0).
  double logValue() const;
  bool isZero() const { return m == 0; }
};
/// a*x + b*y for weights a, b >= 0.
Scaled weightedSum(double a, const Scaled& x, double b, const Scaled& y);
/// x * y.
Scaled product(const Scaled& x, const Scaled& y);
/// x / y as a plain double (y nonzero).
double ratio(const Scaled& x, const Scaled& y);

/// The BDD manager. Variables are identified by their level (0 = top).
class Bdd {
 public:
  /// index << 1 | complement bit.
  using Ref = uint32_t;
  static constexpr Ref kTrue = 0;
  static constexpr Ref kFalse = 1;
  static constexpr uint32_t kTerminalLevel = 0xFFFFFFFFu;

  /// A manager over `levels` variables that refuses to grow past `maxNodes`.
  Bdd(uint32_t levels, size_t maxNodes);

  /// The function "variable at `level` is true".
  Ref variable(uint32_t level);
  static Ref negate(Ref f) { return f ^ 1u; }
  Ref conj(Ref f, Ref g);
  Ref disj(Ref f, Ref g) { return negate(conj(negate(f), negate(g))); }
  /// Conjunction (or disjunction) of many, combined pairwise as a balanced tree.
  Ref conjAll(std::vector<Ref> fs);
  Ref disjAll(std::vector<Ref> fs);

  uint32_t levels() const { return levels_; }
  /// Changes the node limit for later operations.
  void setMaxNodes(size_t maxNodes) { maxNodes_ = maxNodes < 16 ? 16 : maxNodes; }
  /// Nodes allocated, terminal included.
  size_t size() const { return nodes_.size(); }
  /// Level of f's top variable (kTerminalLevel for constants).
  uint32_t level(Ref f) const { return nodes_[f >> 1].level; }
  /// Number of distinct nodes reachable from `roots` (terminal included).
  size_t countNodes(const std::vector<Ref>& roots) const;

  /// The internal nodes reachable from `roots`, in increasing index order
  /// (children before parents): the sweep an evaluation walks.
  std::vector<uint32_t> sweepOf(const std::vector<Ref>& roots) const;

  /// Probabilities of every node of `sweep` and of its complement, for
  /// P(level true) = pTrue[level], P(level false) = pFalse[level]. `pos` and
  /// `neg` are indexed by node index and sized by the call.
  void evaluate(const std::vector<uint32_t>& sweep, const std::vector<double>& pTrue,
                const std::vector<double>& pFalse, std::vector<Scaled>& pos, std::vector<Scaled>& neg) const;
  /// The probability of f after evaluate().
  static const Scaled& valueOf(Ref f, const std::vector<Scaled>& pos, const std::vector<Scaled>& neg) {
    return (f & 1u) ? neg[f >> 1] : pos[f >> 1];
  }

  /// An internal node: its variable's level and children (hi is never
  /// complemented; lo may be).
  struct NodeView {
    uint32_t level;
    Ref hi;
    Ref lo;
  };
  NodeView node(uint32_t index) const { return {nodes_[index].level, nodes_[index].hi, nodes_[index].lo}; }

  /// Discards everything but the nodes reachable from `roots`, which are
  /// rewritten in place to their new references.
  void compact(std::vector<Ref*> roots);

 private:
  struct Node {
    uint32_t level;
    Ref hi;  ///< never complemented
    Ref lo;
  };
  struct CacheEntry {
    Ref f = 0xFFFFFFFFu, g = 0, r = 0;
  };

  Ref make(uint32_t level, Ref hi, Ref lo);
  Ref conjRec(Ref f, Ref g);
  void growUnique();
  void growCache();
  static size_t hashNode(uint32_t level, Ref hi, Ref lo);
  size_t cacheSlot(Ref f, Ref g) const {
    uint64_t h = (static_cast<uint64_t>(f) << 32 | g) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 29;
    return static_cast<size_t>(h * 0xBF58476D1CE4E5B9ull >> 32) & cacheMask_;
  }
  static constexpr size_t kMaxCache = size_t{1} << 23;  ///< entries (12 bytes each)

  uint32_t levels_;
  size_t maxNodes_;
  std::vector<Node> nodes_;
  std::vector<uint32_t> unique_;  ///< open addressing; 0 = empty (the terminal is never stored)
  size_t uniqueMask_ = 0;
  std::vector<CacheEntry> cache_;
  size_t cacheMask_ = 0;
  size_t cacheInserts_ = 0;
};

}  // namespace semap::inference
