#pragma once
/// @file Top-down compilation of a CNF into a smooth d-DNNF (the route of
/// c2d, dsharp and ProbLog2's `-k ddnnf`): DPLL search with unit propagation
/// (two watched literals), decomposition of the residual formula into
/// variable-disjoint components, and a cache of compiled components keyed by
/// their variables and non-binary clauses (sharpSAT's component caching). The
/// trace of the search is the circuit: a decision on x is the deterministic
/// OR (x ∧ A) ∨ (¬x ∧ B), a split into components a decomposable AND, and
/// each branch names the literals it implied and the variables it left free,
/// so the circuit is smooth and any literal weights evaluate it, conditioning
/// on a literal included (weight 0 on its negation).
///
/// Literals are 2·variable + (1 if negated). The compiler learns no clauses:
/// on formulas whose search meets many conflicts it is exponential where a
/// CDCL-based compiler is not; Tseitin encodings of ground programs (every
/// gate variable defined by its inputs) rarely do.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bdd.hpp"  // Scaled

namespace semap::inference {

/// A formula in conjunctive normal form over variables 0..variables−1.
class Cnf {
 public:
  explicit Cnf(uint32_t variables = 0) : variables_(variables) { start_.push_back(0); }
  static uint32_t literal(uint32_t variable, bool negated) { return 2 * variable + (negated ? 1u : 0u); }
  static uint32_t variableOf(uint32_t literal) { return literal >> 1; }
  static uint32_t negate(uint32_t literal) { return literal ^ 1u; }

  /// A new variable's index.
  uint32_t addVariable() { return variables_++; }
  /// Adds a clause (duplicate literals are dropped; a tautology is skipped).
  void addClause(std::vector<uint32_t> literals);

  uint32_t variables() const { return variables_; }
  size_t clauses() const { return start_.size() - 1; }
  const uint32_t* clauseBegin(size_t c) const { return lits_.data() + start_[c]; }
  const uint32_t* clauseEnd(size_t c) const { return lits_.data() + start_[c + 1]; }
  size_t clauseSize(size_t c) const { return start_[c + 1] - start_[c]; }
  /// Whether a clause is empty (the formula is false).
  bool hasEmptyClause() const { return empty_; }

 private:
  uint32_t variables_;
  std::vector<uint32_t> lits_;
  std::vector<uint32_t> start_;
  bool empty_ = false;
};

/// A smooth deterministic decomposable negation normal form circuit, its
/// nodes in topological order (children first).
class Ddnnf {
 public:
  enum class Kind : uint8_t { False, True, Literal, Free, And, Or };
  struct Node {
    Kind kind;
    uint32_t a;  ///< Literal: the literal; Free: the variable; And/Or: first child in children()
    uint32_t b;  ///< And/Or: one past the last child
  };
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<uint32_t>& children() const { return kids_; }
  uint32_t root() const { return root_; }
  size_t size() const { return nodes_.size(); }
  /// Edges (children of And and Or nodes).
  size_t edges() const { return kids_.size(); }

  /// Weighted model count of every node: `weight` has one entry per literal
  /// (2 per variable); `value` is sized by the call.
  void evaluate(const std::vector<double>& weight, std::vector<Scaled>& value) const;
  /// After evaluate(): d value(root) / d weight(l) for every literal l
  /// (`derivative`, sized by the call), so that the weighted count of the
  /// models where l holds is weight(l) · derivative[l]. One pass from the
  /// root down; And nodes use prefix and suffix products, never a division.
  void differentiate(const std::vector<Scaled>& value, uint32_t variables, std::vector<Scaled>& derivative) const;
  /// The most probable model: max-product with ln weights (`logWeight`, per
  /// literal), returning its ln weight and setting `model` (per variable: 1
  /// true, 0 false) for every variable of the circuit; −infinity when the
  /// circuit is false.
  double maximize(const std::vector<double>& logWeight, std::vector<char>& model) const;

 private:
  friend class DdnnfBuilder;
  std::vector<Node> nodes_;
  std::vector<uint32_t> kids_;
  uint32_t root_ = 0;
};

/// What a compilation did, for benchmarks and logs.
struct DdnnfStats {
  size_t decisions = 0;   ///< branches searched
  size_t conflicts = 0;   ///< branches closed by a conflict
  size_t cacheHits = 0;   ///< components found compiled
  size_t components = 0;  ///< components compiled
  size_t cacheBytes = 0;  ///< keys held when the compilation ended
  size_t work = 0;        ///< clause visits (propagation's watches, decomposition's occurrences)
};

/// Bounds of one compilation.
struct DdnnfLimits {
  size_t maxNodes = 50000000;           ///< circuit nodes, past which it throws ModelError
  size_t maxWork = SIZE_MAX;            ///< clause visits (DdnnfStats::work), past which it throws ModelError
  size_t cacheBytes = size_t{1} << 30;  ///< component keys held, past which the cache is emptied
};

/// Compiles `cnf` over the variables `scope` (each variable of a clause must
/// be in it; a variable of the scope in no clause is free) into a d-DNNF,
/// smooth in the variables `named` marks (one entry per variable). The
/// others must be defined by the rest (a Tseitin gate: never free once its
/// inputs are set) and weigh 1 either way: their literals are left out of
/// the circuit, which is most of its edges. Throws ModelError past the
/// limits' nodes or work; the component cache is emptied whenever its keys
/// pass the limits' bytes (the result does not change, only the time). The search runs on a thread of its own with a
/// large stack: its depth is the number of decisions on a branch.
Ddnnf compileDdnnf(const Cnf& cnf, const std::vector<uint32_t>& scope, const std::vector<char>& named,
                   const DdnnfLimits& limits, DdnnfStats* stats = nullptr);

}  // namespace semap::inference
