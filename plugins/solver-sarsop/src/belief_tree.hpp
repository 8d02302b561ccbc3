#pragma once
// SARSOP's belief tree: nodes are reachable beliefs (identical beliefs reached
// along different paths share one node, so the "tree" is a DAG), each with its
// cached bounds and, once expanded, one branch per action holding the action's
// reward, its bounds Q(b,a) and one edge per possible observation.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "lower_bound.hpp"
#include "upper_bound.hpp"
#include "semap/pomdp/backup.hpp"

namespace semap::sarsop {

/// One observation after an action: p(o|b,a) and the node of b_ao.
struct ObservationEdge {
  int observation = 0;
  double probability = 0;
  int child = -1;
};

/// One action at a node.
struct ActionBranch {
  double reward = 0;  ///< r(b,a) = R(.,a).b (domain reward)
  double qLower = 0;  ///< r + IR(b) + g sum_o p(o) V_lower(b_ao)
  double qUpper = 0;  ///< the same with the upper bound
  uint32_t edgeBegin = 0, edgeEnd = 0;
  bool pruned = false;  ///< Q_upper(b,a) < max_a' Q_lower(b,a'): never optimal here
};

/// One belief of the tree.
struct BeliefNode {
  SparseBelief belief;
  uint64_t hash = 0;
  LowerCache lower;
  UpperCache upper;
  int64_t upperPoint = -1;   ///< this belief's point in the upper bound, -1 if none
  int32_t firstBranch = -1;  ///< branches [firstBranch, firstBranch + |A|) once expanded
  double irValue = 0;        ///< value of the best IR choices at the belief
  std::vector<int> irChoices;
  double entropy = 0;
  int bin = -1;              ///< selective deep sampling cell, -1 when not binned
  double binnedLower = 0;    ///< lower value last reported to the cell
  bool expanded() const { return firstBranch >= 0; }
};

/// The nodes and their branches and edges, in flat arrays (indices, never
/// pointers, so the arrays can grow).
class BeliefTree {
 public:
  /// Beliefs whose masses differ by at most 2 `quantum` each are one node
  /// (kDefaultQuantum unless the engine asks for less; see SarsopEngine).
  static constexpr double kDefaultQuantum = 1e-9;
  explicit BeliefTree(int numActions, double quantum = kDefaultQuantum) : numActions_(numActions), quantum_(quantum) {}
  double quantum() const { return quantum_; }

  int numActions() const { return numActions_; }
  size_t size() const { return nodes_.size(); }
  BeliefNode& node(int i) { return nodes_[static_cast<size_t>(i)]; }
  const BeliefNode& node(int i) const { return nodes_[static_cast<size_t>(i)]; }
  ActionBranch& branch(int i, int a) { return branches_[static_cast<size_t>(nodes_[i].firstBranch + a)]; }
  const ActionBranch& branch(int i, int a) const { return branches_[static_cast<size_t>(nodes_[i].firstBranch + a)]; }
  const ObservationEdge* edgesBegin(const ActionBranch& br) const { return edges_.data() + br.edgeBegin; }
  const ObservationEdge* edgesEnd(const ActionBranch& br) const { return edges_.data() + br.edgeEnd; }

  /// The node of belief b, created if new (`created` says which).
  int findOrAdd(SparseBelief&& b, bool& created);

  /// Expands node i: successors of every action (computed in parallel over
  /// actions through semap::parallel when `parallel`, inserted in action and
  /// observation order either way, so the tree is the same). Returns the new
  /// nodes. Branch rewards are set; Q values are left to the caller.
  std::vector<int> expand(int i, const pomdp::BackupContext& context, bool parallel);

  /// Hash of a belief, insensitive to rounding below the quantum.
  uint64_t hashOf(const SparseBelief& b) const;

 private:
  bool sameBelief(const SparseBelief& a, const SparseBelief& b) const;
  int numActions_;
  double quantum_;
  std::vector<BeliefNode> nodes_;
  std::vector<ActionBranch> branches_;
  std::vector<ObservationEdge> edges_;
  std::unordered_multimap<uint64_t, int> index_;
};

/// -sum_s b(s) ln b(s).
double entropy(const SparseBelief& b);

}  // namespace semap::sarsop
