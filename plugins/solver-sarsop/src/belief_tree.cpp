#include "belief_tree.hpp"

#include <cmath>

#include "semap/core/parallel.hpp"
#include "semap/core/seeder.hpp"

namespace semap::sarsop {

bool BeliefTree::sameBelief(const SparseBelief& a, const SparseBelief& b) const {
  if (a.index != b.index) return false;
  for (size_t k = 0; k < a.mass.size(); ++k)
    if (std::abs(a.mass[k] - b.mass[k]) > 2 * quantum_) return false;
  return true;
}

uint64_t BeliefTree::hashOf(const SparseBelief& b) const {
  uint64_t h = 0x9e3779b97f4a7c15ULL;
  for (size_t k = 0; k < b.index.size(); ++k) {
    h = splitmix64(h ^ static_cast<uint64_t>(b.index[k]));
    h = splitmix64(h ^ static_cast<uint64_t>(std::llround(b.mass[k] / quantum_)));
  }
  return h;
}

double entropy(const SparseBelief& b) {
  double h = 0;
  for (double m : b.mass)
    if (m > 0) h -= m * std::log(m);
  return h;
}

int BeliefTree::findOrAdd(SparseBelief&& b, bool& created) {
  const uint64_t h = hashOf(b);
  auto range = index_.equal_range(h);
  for (auto it = range.first; it != range.second; ++it) {
    if (sameBelief(nodes_[static_cast<size_t>(it->second)].belief, b)) {
      created = false;
      return it->second;
    }
  }
  const int id = static_cast<int>(nodes_.size());
  BeliefNode node;
  node.belief = std::move(b);
  node.hash = h;
  node.entropy = entropy(node.belief);
  nodes_.push_back(std::move(node));
  index_.emplace(h, id);
  created = true;
  return id;
}

std::vector<int> BeliefTree::expand(int i, const pomdp::BackupContext& context, bool parallel) {
  std::vector<int> created;
  if (nodes_[static_cast<size_t>(i)].expanded()) return created;
  const int A = numActions_;
  std::vector<std::vector<pomdp::BeliefSuccessor>> next(static_cast<size_t>(A));
  std::vector<double> rewards(static_cast<size_t>(A));
  const SparseBelief& b = nodes_[static_cast<size_t>(i)].belief;
  auto work = [&](size_t a) {
    next[a] = pomdp::successors(context, b, static_cast<int>(a));
    rewards[a] = b.dot(context.reward(static_cast<int>(a)));
  };
  if (parallel)
    parallel::forEach(0, static_cast<size_t>(A), work);
  else
    for (size_t a = 0; a < static_cast<size_t>(A); ++a) work(a);

  // insertion in a fixed order: the same tree serially and in parallel
  const int32_t first = static_cast<int32_t>(branches_.size());
  for (int a = 0; a < A; ++a) {
    ActionBranch br;
    br.reward = rewards[static_cast<size_t>(a)];
    br.edgeBegin = static_cast<uint32_t>(edges_.size());
    for (auto& succ : next[static_cast<size_t>(a)]) {
      bool isNew = false;
      const int child = findOrAdd(std::move(succ.belief), isNew);
      if (isNew) created.push_back(child);
      edges_.push_back(ObservationEdge{succ.observation, succ.probability, child});
    }
    br.edgeEnd = static_cast<uint32_t>(edges_.size());
    branches_.push_back(br);
  }
  nodes_[static_cast<size_t>(i)].firstBranch = first;
  return created;
}

}  // namespace semap::sarsop
