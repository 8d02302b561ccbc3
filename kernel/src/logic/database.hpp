#pragma once
// The clause database of a Program (internal to the logic area): clauses
// compiled from read terms, annotated disjunctions, predicates with a
// first-argument index.

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "semap/core/diagnostics.hpp"
#include "semap/logic/reader.hpp"
#include "semap/logic/term.hpp"

namespace semap::logic {

/// One clause of a predicate. Templates share numbered variables 0..nvars-1.
struct Clause {
  TermId head = 0;
  TermId body = 0;  ///< `true` for facts
  uint32_t nvars = 0;
  int ad = -1;         ///< annotated disjunction (probabilistic clause) or -1
  int headIndex = 0;   ///< which head of the AD this clause derives
  bool negative = false;  ///< a negative head literal (\+h :- b)
  bool library = false;
  SourceLocation location;
  /// Where the body's subterms are written (shared by an AD's clauses), for
  /// errors at the goal that raised them.
  std::shared_ptr<const std::vector<TermSite>> sites;
};

/// p1::h1; ...; pn::hn :- body  (a probabilistic clause is an AD with one head).
struct AnnotatedDisjunction {
  std::vector<TermId> heads;
  std::vector<TermId> probabilities;  ///< expressions, evaluated after the body
  TermId body = 0;
  uint32_t nvars = 0;
  /// The variables that identify a grounding of the clause (all but those
  /// local to findall/negation-like meta calls of the body).
  std::vector<uint32_t> keyVars;
  SourceLocation location;
  std::shared_ptr<const std::vector<TermSite>> sites;
};

/// The clauses of one name/arity.
struct Predicate {
  SymbolId name = 0;
  uint32_t arity = 0;
  std::vector<uint32_t> clauses;     ///< positive clauses, in order
  std::vector<uint32_t> negClauses;  ///< negative head literals
  bool factsOnly = true;             ///< every clause has an empty body
  bool library = false;              ///< defined by a built-in library
  // first-argument index, built on demand
  bool indexed = false;
  std::unordered_map<TermId, std::vector<uint32_t>> byFirst;
  std::vector<uint32_t> varFirst;  ///< clauses whose first argument is a variable
};

inline uint64_t predicateKey(SymbolId name, uint32_t arity) {
  return (static_cast<uint64_t>(name) << 32) | arity;
}

struct Database {
  std::vector<Clause> clauses;
  std::vector<AnnotatedDisjunction> ads;
  std::unordered_map<uint64_t, Predicate> predicates;      ///< user predicates
  std::unordered_map<uint64_t, Predicate> libPredicates;   ///< library predicates
};

}  // namespace semap::logic
