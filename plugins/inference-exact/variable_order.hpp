#pragma once
/// @file Static BDD variable orders read off the ground program's structure.

#include <string>
#include <vector>

#include "semap/logic/ground_program.hpp"

namespace semap::inference {

/// How the exact backend orders the facts' BDD variables.
enum class OrderHeuristic {
  TopDown,  ///< by the first node that uses each fact, latest first: parents' facts above their children's
  Dfs,    ///< depth-first, first-visit order of facts from the queries and evidence
  Force,  ///< FORCE (Aloul et al. 2003): hyperedge centre-of-gravity placement, started from Dfs
  Index,  ///< the facts' own order in the program
};

/// Parses "topdown", "dfs", "force", "index".
OrderHeuristic parseOrderHeuristic(const std::string& text);

/// Every fact of `program` exactly once, the facts of an annotated-disjunction
/// group next to each other and in the group's order. `roots` (literals) are
/// where the depth-first walk starts; nodes they do not reach come after.
std::vector<int> factOrder(const logic::GroundProgram& program, const std::vector<logic::Literal>& roots,
                           OrderHeuristic heuristic);

}  // namespace semap::inference
