#include "semap/pomdp/policy_graph.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <unordered_map>

#include "semap/core/error.hpp"
#include "semap/pomdp/belief.hpp"

namespace semap::pomdp {

namespace {

// Beliefs equal within 1e-9 (L1) are one node: a hash of the values rounded
// to 1e-7 finds the candidates, L1 decides.
uint64_t roughHash(const Vector& b) {
  uint64_t h = 1469598103934665603ull;
  for (Eigen::Index s = 0; s < b.size(); ++s) {
    const auto q = static_cast<int64_t>(std::llround(b[s] * 1e7));
    h = (h ^ static_cast<uint64_t>(q)) * 1099511628211ull;
  }
  return h;
}

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out;
}

std::string number(double x, int digits) {
  std::ostringstream s;
  s << std::setprecision(digits) << x;
  return s.str();
}

}  // namespace

PolicyGraph buildPolicyGraph(const Model& model, const Policy& policy, const Vector& initialBelief,
                             const PolicyGraphOptions& options) {
  if (policy.empty()) throw ModelError("policy graph: the policy has no vectors");
  for (size_t i = 0; i < policy.size(); ++i) {
    const AlphaVector& v = policy.vectors[i];
    if (v.values.size() != model.numStates() || v.action < 0 || v.action >= model.numActions())
      throw ModelError("policy graph: vector " + std::to_string(i) + " does not fit model '" + model.name + "' (" +
                       std::to_string(v.values.size()) + " entries, action " + std::to_string(v.action) + ")");
  }
  PolicyGraph graph;
  std::unordered_multimap<uint64_t, int> index;
  auto nodeOf = [&](const Vector& b, int depth) -> int {
    const uint64_t h = roughHash(b);
    auto range = index.equal_range(h);
    for (auto it = range.first; it != range.second; ++it)
      if ((graph.nodes[static_cast<size_t>(it->second)].belief - b).lpNorm<1>() <= 1e-9) return it->second;
    if (graph.nodes.size() >= options.maxNodes) {
      graph.truncated = true;
      return -1;
    }
    PolicyGraphNode n;
    n.belief = b;
    n.depth = depth;
    const size_t best = policy.best(b);
    n.action = policy.vectors[best].action;
    n.value = policy.vectors[best].values.dot(b);
    if (!model.informationRewards.empty()) bestInformationReward(model, b, &n.irChoices);
    graph.nodes.push_back(std::move(n));
    const int id = static_cast<int>(graph.nodes.size() - 1);
    index.emplace(h, id);
    return id;
  };

  nodeOf(initialBelief, 0);
  std::deque<int> queue{0};
  while (!queue.empty()) {
    const int id = queue.front();
    queue.pop_front();
    if (graph.nodes[static_cast<size_t>(id)].depth >= options.maxDepth) continue;
    const Vector b = graph.nodes[static_cast<size_t>(id)].belief;
    const int a = graph.nodes[static_cast<size_t>(id)].action;
    const int depth = graph.nodes[static_cast<size_t>(id)].depth;
    const Vector p = observationDistribution(model, b, a);
    std::vector<int> order;
    for (int o = 0; o < model.numObservations(); ++o)
      if (p[o] > 0) order.push_back(o);
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return p[x] > p[y]; });
    double dropped = 0;
    int followed = 0;
    for (int o : order) {
      if (p[o] < options.minProbability || (options.maxBranch > 0 && followed >= options.maxBranch)) {
        dropped += p[o];
        continue;
      }
      const Vector next = updateBelief(model, b, a, o);
      const size_t before = graph.nodes.size();
      const int to = nodeOf(next, depth + 1);
      if (to < 0) {
        dropped += p[o];
        continue;
      }
      ++followed;
      graph.edges.push_back({id, to, o, p[o]});
      if (graph.nodes.size() > before) queue.push_back(to);
    }
    graph.nodes[static_cast<size_t>(id)].expanded = true;
    graph.droppedProbability = std::max(graph.droppedProbability, dropped);
  }
  return graph;
}

void writePolicyGraphDot(const Model& model, const PolicyGraph& graph, std::ostream& out) {
  out << "digraph \"" << escape(model.name) << "\" {\n";
  out << "  node [shape=box, fontname=\"Helvetica\"];\n  edge [fontname=\"Helvetica\", fontsize=10];\n";
  if (graph.truncated) out << "  // truncated: the node limit was reached; nodes without edges out were not expanded\n";
  for (size_t i = 0; i < graph.nodes.size(); ++i) {
    const PolicyGraphNode& n = graph.nodes[i];
    // names are escaped one by one: the label's own line breaks are dot's "\n"
    std::string label = escape(model.actionNames[static_cast<size_t>(n.action)]);
    for (size_t f = 0; f < n.irChoices.size(); ++f)
      if (n.irChoices[f] >= 0) {
        const auto& factor = model.informationRewards[f];
        label += "\\n" + escape(factor.name) + " = " + escape(factor.choiceNames[static_cast<size_t>(n.irChoices[f])]);
      }
    label += "\\nV = " + number(n.value, 5);
    // the three likeliest states
    std::vector<int> states;
    for (int s = 0; s < model.numStates(); ++s)
      if (n.belief[s] > 0) states.push_back(s);
    std::stable_sort(states.begin(), states.end(), [&](int x, int y) { return n.belief[x] > n.belief[y]; });
    for (size_t k = 0; k < states.size() && k < 3; ++k)
      label += "\\n" + escape(model.stateNames[static_cast<size_t>(states[k])]) + " " + number(n.belief[states[k]], 3);
    if (states.size() > 3) label += "\\n(" + std::to_string(states.size() - 3) + " more states)";
    out << "  n" << i << " [label=\"" << label << "\"";
    // the root bold, a leaf dashed: one style attribute, both when both
    if (i == 0 || !n.expanded)
      out << ", style=\"" << (i == 0 ? "bold" : "") << (i == 0 && !n.expanded ? "," : "")
          << (n.expanded ? "" : "dashed") << "\"";
    out << "];\n";
  }
  for (const PolicyGraphEdge& e : graph.edges)
    out << "  n" << e.from << " -> n" << e.to << " [label=\""
        << escape(model.observationNames[static_cast<size_t>(e.observation)]) << "\\n"
        << number(e.probability, 3) << "\"];\n";
  out << "}\n";
}

}  // namespace semap::pomdp
