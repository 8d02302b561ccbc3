#pragma once
/// @file A ground probabilistic logic program: the value type the logic
/// engine produces and every inference backend consumes (ProbLog2's
/// LogicFormula in spirit). Acyclic: cycles are broken by the engine.

#include <cstdint>
#include <ostream>
#include <random>
#include <string>
#include <vector>

namespace semap::logic {

/// A literal of the ground program: node index + 1, negated when negative.
/// 0 is never a valid literal.
using Literal = int32_t;
inline Literal positive(int32_t nodeIndex) { return nodeIndex + 1; }
inline int32_t nodeOf(Literal l) { return (l > 0 ? l : -l) - 1; }
inline bool isNegated(Literal l) { return l < 0; }

/// A probabilistic fact (or one head of an annotated disjunction).
struct ProbabilisticFact {
  std::string name;    ///< the ground atom, e.g. "at(cocacola,kitchen_table)"
  double probability;  ///< P(fact)
  int group = -1;      ///< index of its ChoiceGroup, -1 for an independent fact
};

/// The heads of one grounding of an annotated disjunction: at most one of its
/// facts is true; fact i with probability p_i, none with 1 - sum p_i.
struct ChoiceGroup {
  std::string name;        ///< for messages, e.g. the AD's source clause
  std::vector<int> facts;  ///< indices into GroundProgram::facts
};

/// Mass a group's members leave unshared below which there is no "none"
/// outcome: `0.7::a; 0.3::b.` leaves 1 − 0.7 − 0.3 = 5.6e−17 in floating
/// point, which is not a possible world (evidence ruling out a and b has
/// probability 0).
constexpr double kChoiceMassTolerance = 1e-12;  ///< until 2026-12-25; kept for plugins that read it

/// The mass of a group of `members` facts that is rounding, not probability:
/// 4 ulps of 1 per member (8.9e-16 for two). Until 2026-12-25 it was
/// kChoiceMassTolerance, 1e-12 for any group, which removed real mass:
/// `0.9999999999995::a; 1e-13::b.` lost its 4e-13 of "neither" (audit Q).
inline double choiceMassTolerance(size_t members) {
  return 4.0 * static_cast<double>(members < 1 ? 1 : members) * 2.220446049250313e-16;
}

/// The weights of a group's chain variables c_1..c_k (fact i = ¬c_1 ∧ … ∧
/// ¬c_(i−1) ∧ c_i): P(c_i) = p_i / r_i and P(¬c_i) = (r_i − p_i) / r_i, with
/// r_i = mass − p_1 − … − p_(i−1) the mass left before member i. A member
/// that takes what is left, to within choiceMassTolerance(k) · mass, is
/// certain (P(c_i) = 1); the members after it are impossible (P(c_i) = 0).
/// Members whose sum passes `mass` by more than that (the reader accepts
/// up to 1e-9 over 1) are scaled to sum to it, as the d-DNNF's weighted
/// count does.
struct ChainWeight {
  double pTrue = 0;
  double pFalse = 1;
};
std::vector<ChainWeight> chainWeights(const std::vector<double>& probabilities, double mass = 1.0);

struct GroundNode {
  enum class Kind : uint8_t { True, Fact, And, Or };
  Kind kind = Kind::True;
  std::vector<Literal> children;  ///< And/Or: literals of earlier nodes only
  int fact = -1;                  ///< Fact: index into GroundProgram::facts
  std::string name;               ///< the derived atom, when the node stands for one
};

struct Query {
  std::string name;  ///< the ground atom as ProbLog prints it
  Literal literal;   ///< its formula; -1 * true node for an atom that cannot hold
};

struct EvidenceItem {
  Literal literal;
  bool value = true;
};

struct ProbabilityUpdate {
  int fact;            ///< index into GroundProgram::facts
  double probability;  ///< new P(fact); a group's facts must still sum to <= 1
};

/// The relevant ground program of a set of queries and evidence.
/// Invariants (checked by validate()): node 0 is True; children of node i are
/// literals of nodes < i; each fact has exactly one Fact node; group facts sum
/// to at most 1 (+1e-9).
struct GroundProgram {
  std::vector<GroundNode> nodes;
  std::vector<ProbabilisticFact> facts;
  std::vector<ChoiceGroup> groups;
  std::vector<Query> queries;
  std::vector<EvidenceItem> evidence;

  GroundProgram();
  static Literal trueLiteral() { return 1; }
  static Literal falseLiteral() { return -1; }

  /// Appends a Fact node for a new probabilistic fact; returns its literal.
  Literal addFact(std::string name, double probability, int group = -1);
  /// Appends an And/Or node over existing literals; returns its literal.
  /// Simplifies: empty And = true, empty Or = false, a single child = itself.
  Literal addAnd(std::vector<Literal> children, std::string name = {});
  Literal addOr(std::vector<Literal> children, std::string name = {});
  /// Starts a new annotated-disjunction group; returns its index.
  int addGroup(std::string name);
  /// The literal of fact i's node.
  Literal factLiteral(int fact) const;

  /// Throws ModelError describing the first broken invariant.
  void validate() const;
  /// A readable dump (one node per line), for debugging and golden tests.
  void print(std::ostream& out) const;

  std::vector<Literal> factNodes_;  ///< fact index -> its literal (kept by addFact)
};

/// The truth value of every node (1 or 0) in the world where exactly the
/// facts with `factTrue[f] != 0` hold: one pass, since children precede
/// their parents. `factTrue` has one entry per fact.
std::vector<char> nodeValues(const GroundProgram& program, const std::vector<char>& factTrue);
/// Whether literal `l` holds, given nodeValues()' result.
inline bool literalHolds(const std::vector<char>& values, Literal l) {
  const bool v = values[static_cast<size_t>(nodeOf(l))] != 0;
  return isNegated(l) ? !v : v;
}
/// ln P(world) of a fact assignment: p or 1 - p for each independent fact,
/// and for each annotated-disjunction group the probability of its true
/// member, or of none (1 - the members' sum). −infinity when two members of
/// one group are true or the world is impossible.
double worldLogProbability(const GroundProgram& program, const std::vector<char>& factTrue);
/// A world drawn from the program's distribution: each independent fact true
/// with its probability, each group's member i with p_i (none with what is
/// left). One uniform draw per fact and per group, in index order.
std::vector<char> sampleWorld(const GroundProgram& program, std::mt19937_64& rng);

}  // namespace semap::logic
