// The exact backend's d-DNNF route (`compiler = ddnnf`): the ground program
// as a CNF, one compiled circuit per evidence set, marginals by one upward
// and one downward pass over it, and MPE by max-product.
//
// The CNF (ProbLog2's encoding, as its d-DNNF and SDD routes write it):
//
// * variable i is ground node i. A fact node's variable is the fact; an And
//   or Or node's is a Tseitin gate, defined by its children with full
//   equivalence clauses (so, once the facts are set, every gate is set by
//   unit propagation, and no gate is ever free);
// * node 0 (true) is a unit clause;
// * an annotated disjunction's members m_1..m_k and a "none" variable n get
//   exactly one true: one clause m_1 ∨ … ∨ m_k ∨ n, and "at most one" as
//   pairs up to 3 of them or as a ladder of prefix-OR gates above
//   (a_i ↔ a_(i−1) ∨ x_i, ¬a_(i−1) ∨ ¬x_i: linear in k, each a_i defined);
// * the evidence set's literals are unit clauses.
//
// Weights per literal: an independent fact p and 1 − p; a member p_i and 1;
// none 1 − Σp_i (0 within logic::choiceMassTolerance(k), as chainWeights has it) and 1;
// gates 1 and 1. A model's weight is then its world's probability, and the
// circuit's weighted count is P(evidence). Every fact of the program and
// every group is in the scope, also those no query reaches (they are free
// at the root, or a small component), so that MPE sets them all.

#include <algorithm>
#include <chrono>
#include <cmath>

#include "exact_backend.hpp"

namespace semap::inference {

using logic::GroundNode;
using logic::Literal;

namespace {
constexpr size_t kMaxCachedCircuits = 4096;
constexpr size_t kPairwiseAtMostOne = 3;
}  // namespace

uint32_t ExactBackend::cnfLiteral(Literal l) const {
  return Cnf::literal(static_cast<uint32_t>(logic::nodeOf(l)), logic::isNegated(l));
}

void ExactBackend::prepareDdnnf(size_t maxNodes, size_t maxWork) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto nodes = static_cast<uint32_t>(program_.nodes.size());
  groupCnf_ = Cnf(nodes);
  groupCnf_.addClause({Cnf::literal(0, false)});
  noneVar_.assign(program_.groups.size(), 0);
  for (size_t g = 0; g < program_.groups.size(); ++g) {
    std::vector<uint32_t> x;
    for (int m : program_.groups[g].facts) x.push_back(cnfLiteral(program_.factLiteral(m)));
    noneVar_[g] = groupCnf_.addVariable();
    x.push_back(Cnf::literal(noneVar_[g], false));
    groupCnf_.addClause(x);  // at least one
    if (x.size() <= kPairwiseAtMostOne) {
      for (size_t i = 0; i < x.size(); ++i)
        for (size_t j = i + 1; j < x.size(); ++j) groupCnf_.addClause({Cnf::negate(x[i]), Cnf::negate(x[j])});
      continue;
    }
    uint32_t prefix = x[0];  // a_1 = x_1
    for (size_t i = 1; i < x.size(); ++i) {
      groupCnf_.addClause({Cnf::negate(prefix), Cnf::negate(x[i])});
      if (i + 1 == x.size()) break;
      const uint32_t a = Cnf::literal(groupCnf_.addVariable(), false);
      groupCnf_.addClause({Cnf::negate(prefix), a});
      groupCnf_.addClause({Cnf::negate(x[i]), a});
      groupCnf_.addClause({Cnf::negate(a), prefix, x[i]});
      prefix = a;
    }
  }
  weight_.assign(2 * static_cast<size_t>(groupCnf_.variables()), 1.0);
  setDdnnfWeights();
  // the circuits name the facts, the groups' "none" and the queries; every
  // other variable is a gate (weight 1, set by the facts). The evidence sets'
  // CNFs add clauses to groupCnf_, never variables
  named_.assign(groupCnf_.variables(), 0);
  for (size_t f = 0; f < program_.facts.size(); ++f)
    named_[Cnf::variableOf(cnfLiteral(program_.factLiteral(static_cast<int>(f))))] = 1;
  for (uint32_t v : noneVar_) named_[v] = 1;
  for (const auto& q : program_.queries) named_[static_cast<size_t>(logic::nodeOf(q.literal))] = 1;
  stats_.variables = groupCnf_.variables();
  circuits_.clear();
  circuitNodes_ = 0;
  ddnnf_ = prepared_ = true;  // usedEvidence() checks it
  stats_.compiler = "ddnnf";
  try {
    circuitFor(usedEvidence({}, true), maxNodes, maxWork);
  } catch (...) {
    ddnnf_ = prepared_ = false;
    stats_.compiler = "obdd";
    circuits_.clear();
    throw;
  }
  stats_.compileSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void ExactBackend::setDdnnfWeights() {
  for (size_t f = 0; f < program_.facts.size(); ++f) {
    const auto& fact = program_.facts[f];
    const uint32_t l = cnfLiteral(program_.factLiteral(static_cast<int>(f)));
    weight_[l] = fact.probability;
    weight_[Cnf::negate(l)] = fact.group >= 0 ? 1.0 : 1.0 - fact.probability;
  }
  for (size_t g = 0; g < program_.groups.size(); ++g) {
    const auto& members = program_.groups[g].facts;
    const double tolerance = logic::choiceMassTolerance(members.size());
    double sum = 0;
    for (int m : members) sum += program_.facts[static_cast<size_t>(m)].probability;
    const double left = 1.0 - sum;
    weight_[Cnf::literal(noneVar_[g], false)] = left < tolerance ? 0.0 : left;
    if (sum > 1.0 + tolerance)  // scaled to 1, as chainWeights does (the count would, less exactly)
      for (int m : members)
        weight_[cnfLiteral(program_.factLiteral(m))] = program_.facts[static_cast<size_t>(m)].probability / sum;
  }
}

const Ddnnf& ExactBackend::circuitFor(const std::vector<Literal>& key, size_t maxNodes, size_t maxWork) {
  if (auto it = circuits_.find(key); it != circuits_.end()) {
    stats_.circuitNodes = it->second.size();
    return it->second;
  }
  // the gates the queries and this evidence reach
  std::vector<char> cone(program_.nodes.size(), 0);
  for (const auto& q : program_.queries) cone[static_cast<size_t>(logic::nodeOf(q.literal))] = 1;
  for (Literal l : key) cone[static_cast<size_t>(logic::nodeOf(l))] = 1;
  for (size_t i = program_.nodes.size(); i-- > 1;)
    if (cone[i])
      for (Literal c : program_.nodes[i].children) cone[static_cast<size_t>(logic::nodeOf(c))] = 1;
  Cnf cnf = groupCnf_;
  std::vector<uint32_t> scope{0};
  size_t gates = 0;
  for (size_t i = 1; i < program_.nodes.size(); ++i) {
    const GroundNode& n = program_.nodes[i];
    if (n.kind == GroundNode::Kind::Fact) {
      scope.push_back(static_cast<uint32_t>(i));
      continue;
    }
    if (!cone[i]) continue;
    scope.push_back(static_cast<uint32_t>(i));
    if (n.kind == GroundNode::Kind::True) {
      cnf.addClause({Cnf::literal(static_cast<uint32_t>(i), false)});
      continue;
    }
    ++gates;
    // And: g -> c_j for each j, (all c_j) -> g; Or: c_j -> g, g -> (some c_j)
    const bool isAnd = n.kind == GroundNode::Kind::And;
    const uint32_t g = Cnf::literal(static_cast<uint32_t>(i), false);
    std::vector<uint32_t> big{isAnd ? g : Cnf::negate(g)};
    for (Literal c : n.children) {
      const uint32_t cl = cnfLiteral(c);
      if (isAnd) {
        cnf.addClause({Cnf::negate(g), cl});
        big.push_back(Cnf::negate(cl));
      } else {
        cnf.addClause({g, Cnf::negate(cl)});
        big.push_back(cl);
      }
    }
    cnf.addClause(big);
  }
  for (uint32_t v = static_cast<uint32_t>(program_.nodes.size()); v < cnf.variables(); ++v) scope.push_back(v);
  for (Literal l : key) cnf.addClause({cnfLiteral(l)});
  stats_.compiledNodes = gates;
  const size_t cacheBytes = static_cast<size_t>(params_.getInt("component_cache_mb")) << 20;
  DdnnfLimits limits;
  limits.maxNodes = maxNodes;
  limits.maxWork = maxWork;
  limits.cacheBytes = cacheBytes;
  Ddnnf circuit = compileDdnnf(cnf, scope, named_, limits, &stats_.search);
  stats_.circuitNodes = circuit.size();
  stats_.circuitEdges = circuit.edges();
  // kept as the OBDD route keeps its evidence sets: the program's own always,
  // then while they hold at most cache_nodes or twice the program's
  if (circuits_.empty()) baseSize_ = circuit.size();
  const size_t budget = std::max(static_cast<size_t>(params_.getInt("cache_nodes")), 2 * baseSize_);
  if (circuits_.empty() || (circuits_.size() < kMaxCachedCircuits && circuitNodes_ + circuit.size() <= budget)) {
    circuitNodes_ += circuit.size();
    stats_.bddNodes = circuitNodes_;
    return circuits_.emplace(key, std::move(circuit)).first->second;
  }
  uncachedCircuit_ = std::move(circuit);
  return uncachedCircuit_;
}

InferenceResult ExactBackend::marginalsDdnnf(const std::vector<Literal>& key) {
  const Ddnnf& circuit = circuitFor(key, static_cast<size_t>(params_.getInt("max_nodes")), SIZE_MAX);
  circuit.evaluate(weight_, dValue_);
  const Scaled pe = dValue_[circuit.root()];
  if (pe.isZero()) throw impossibleEvidence(key);
  circuit.differentiate(dValue_, static_cast<uint32_t>(weight_.size() / 2), dDerivative_);
  InferenceResult result;
  result.evidenceProbability = pe.value();
  result.logEvidenceProbability = pe.logValue();
  result.marginals.reserve(program_.queries.size());
  for (const auto& q : program_.queries) {
    const uint32_t l = cnfLiteral(q.literal);
    const Scaled pq = product(Scaled::of(weight_[l]), dDerivative_[l]);
    result.marginals.push_back(Marginal{q.name, std::clamp(ratio(pq, pe), 0.0, 1.0), 0.0});
  }
  return result;
}

Explanation ExactBackend::explainDdnnf(const std::vector<Literal>& key) {
  const Ddnnf& circuit = circuitFor(key, static_cast<size_t>(params_.getInt("max_nodes")), SIZE_MAX);
  std::vector<double> logWeight(weight_.size());
  for (size_t l = 0; l < weight_.size(); ++l) logWeight[l] = std::log(weight_[l]);
  std::vector<char> model(weight_.size() / 2, 0);
  const double best = circuit.maximize(logWeight, model);
  if (std::isinf(best) && best < 0) throw impossibleEvidence(key);
  Explanation out;
  out.facts.assign(program_.facts.size(), 0);
  for (size_t f = 0; f < program_.facts.size(); ++f)
    out.facts[f] = model[Cnf::variableOf(cnfLiteral(program_.factLiteral(static_cast<int>(f))))];
  out.logProbability = best;
  return out;
}

}  // namespace semap::inference
