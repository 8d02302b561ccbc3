// GroundProgram: construction helpers with light simplification, the
// invariant check every backend relies on, and a readable dump.

#include "semap/logic/ground_program.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_set>

#include "semap/core/error.hpp"

namespace semap::logic {

namespace {

std::string literalText(Literal l) {
  std::ostringstream os;
  if (isNegated(l)) os << '-';
  os << nodeOf(l);
  return os.str();
}

void checkLiteral(const GroundProgram& gp, Literal l, size_t limit, const char* what) {
  if (l == 0) throw ModelError(std::string("ground program: ") + what + " uses literal 0 (never valid)");
  const auto node = static_cast<size_t>(nodeOf(l));
  if (node >= limit) {
    std::ostringstream os;
    os << "ground program: " << what << " uses literal " << l << " of node " << node << ", but only "
       << limit << " node(s) precede it (of " << gp.nodes.size() << ")";
    throw ModelError(os.str());
  }
}

// Shared simplification of And (isAnd) and Or: the neutral element is
// dropped, the absorbing one (or a complementary pair) decides the node,
// duplicates are removed. Returns 0 when a real node must be created.
Literal simplify(std::vector<Literal>& children, bool isAnd) {
  const Literal neutral = isAnd ? GroundProgram::trueLiteral() : GroundProgram::falseLiteral();
  const Literal absorbing = -neutral;
  std::vector<Literal> kept;
  kept.reserve(children.size());
  std::unordered_set<Literal> seen;
  for (Literal c : children) {
    if (c == neutral) continue;
    if (c == absorbing) return absorbing;
    if (seen.count(-c)) return absorbing;
    if (seen.insert(c).second) kept.push_back(c);
  }
  if (kept.empty()) return neutral;
  if (kept.size() == 1) return kept.front();
  children = std::move(kept);
  return 0;
}

}  // namespace

std::vector<ChainWeight> chainWeights(const std::vector<double>& probabilities, double mass) {
  std::vector<ChainWeight> out(probabilities.size());
  const double tolerance = choiceMassTolerance(probabilities.size()) * mass;
  double total = 0;
  for (double p : probabilities) total += p;
  const double scale = total > mass + tolerance ? mass / total : 1.0;
  double rem = mass;
  for (size_t i = 0; i < probabilities.size(); ++i) {
    const double p = probabilities[i] * scale;
    if (rem <= tolerance) {
      out[i] = {0.0, 1.0};  // nothing left: impossible
    } else if (p >= rem - tolerance) {
      out[i] = {1.0, 0.0};  // takes what is left
    } else {
      out[i] = {p / rem, (rem - p) / rem};
    }
    rem = p >= rem - tolerance ? 0.0 : rem - p;
  }
  return out;
}

GroundProgram::GroundProgram() {
  GroundNode t;
  t.kind = GroundNode::Kind::True;
  t.name = "true";
  nodes.push_back(std::move(t));
}

Literal GroundProgram::addFact(std::string name, double probability, int group) {
  if (group < -1 || group >= static_cast<int>(groups.size())) {
    std::ostringstream os;
    os << "ground program: fact '" << name << "' names group " << group << ", but " << groups.size()
       << " group(s) exist";
    throw ModelError(os.str());
  }
  if (!(probability >= 0.0 && probability <= 1.0)) {
    std::ostringstream os;
    os << "ground program: fact '" << name << "' has probability " << probability
       << ", outside [0, 1]";
    throw ModelError(os.str());
  }
  const int index = static_cast<int>(facts.size());
  GroundNode node;
  node.kind = GroundNode::Kind::Fact;
  node.fact = index;
  node.name = name;
  facts.push_back(ProbabilisticFact{std::move(name), probability, group});
  if (group >= 0) groups[static_cast<size_t>(group)].facts.push_back(index);
  const Literal lit = positive(static_cast<int32_t>(nodes.size()));
  nodes.push_back(std::move(node));
  factNodes_.push_back(lit);
  return lit;
}

Literal GroundProgram::addAnd(std::vector<Literal> children, std::string name) {
  for (Literal c : children) checkLiteral(*this, c, nodes.size(), "an And node");
  if (Literal s = simplify(children, true)) return s;
  GroundNode node;
  node.kind = GroundNode::Kind::And;
  node.children = std::move(children);
  node.name = std::move(name);
  const Literal lit = positive(static_cast<int32_t>(nodes.size()));
  nodes.push_back(std::move(node));
  return lit;
}

Literal GroundProgram::addOr(std::vector<Literal> children, std::string name) {
  for (Literal c : children) checkLiteral(*this, c, nodes.size(), "an Or node");
  if (Literal s = simplify(children, false)) return s;
  GroundNode node;
  node.kind = GroundNode::Kind::Or;
  node.children = std::move(children);
  node.name = std::move(name);
  const Literal lit = positive(static_cast<int32_t>(nodes.size()));
  nodes.push_back(std::move(node));
  return lit;
}

int GroundProgram::addGroup(std::string name) {
  groups.push_back(ChoiceGroup{std::move(name), {}});
  return static_cast<int>(groups.size()) - 1;
}

Literal GroundProgram::factLiteral(int fact) const {
  if (fact < 0 || static_cast<size_t>(fact) >= factNodes_.size()) {
    std::ostringstream os;
    os << "ground program: no fact " << fact << " (" << factNodes_.size() << " facts)";
    throw ModelError(os.str());
  }
  return factNodes_[static_cast<size_t>(fact)];
}

void GroundProgram::validate() const {
  if (nodes.empty() || nodes[0].kind != GroundNode::Kind::True)
    throw ModelError("ground program: node 0 must be the True node");
  std::vector<int> factNode(facts.size(), -1);
  for (size_t i = 0; i < nodes.size(); ++i) {
    const GroundNode& n = nodes[i];
    switch (n.kind) {
      case GroundNode::Kind::True:
        if (i != 0) throw ModelError("ground program: node " + std::to_string(i) + " is a second True node");
        break;
      case GroundNode::Kind::Fact: {
        if (n.fact < 0 || static_cast<size_t>(n.fact) >= facts.size())
          throw ModelError("ground program: node " + std::to_string(i) + " names fact " +
                           std::to_string(n.fact) + ", but there are " + std::to_string(facts.size()));
        int& slot = factNode[static_cast<size_t>(n.fact)];
        if (slot >= 0)
          throw ModelError("ground program: fact " + std::to_string(n.fact) + " has two nodes, " +
                           std::to_string(slot) + " and " + std::to_string(i));
        slot = static_cast<int>(i);
        if (!n.children.empty())
          throw ModelError("ground program: fact node " + std::to_string(i) + " has children");
        break;
      }
      case GroundNode::Kind::And:
      case GroundNode::Kind::Or:
        for (Literal c : n.children) {
          const std::string what = "node " + std::to_string(i);
          checkLiteral(*this, c, i, what.c_str());
        }
        break;
    }
  }
  for (size_t f = 0; f < facts.size(); ++f) {
    if (factNode[f] < 0) throw ModelError("ground program: fact " + std::to_string(f) + " ('" + facts[f].name + "') has no node");
    if (f < factNodes_.size() && factNodes_[f] != positive(factNode[f]))
      throw ModelError("ground program: factNodes_ of fact " + std::to_string(f) + " disagrees with its node");
    const double p = facts[f].probability;
    if (!(p >= 0.0 && p <= 1.0) || !std::isfinite(p)) {
      std::ostringstream os;
      os << "ground program: fact '" << facts[f].name << "' has probability " << p << ", outside [0, 1]";
      throw ModelError(os.str());
    }
    const int g = facts[f].group;
    if (g < -1 || g >= static_cast<int>(groups.size()))
      throw ModelError("ground program: fact '" + facts[f].name + "' names group " + std::to_string(g) +
                       " of " + std::to_string(groups.size()));
  }
  if (!factNodes_.empty() && factNodes_.size() != facts.size())
    throw ModelError("ground program: factNodes_ has " + std::to_string(factNodes_.size()) + " entries for " +
                     std::to_string(facts.size()) + " facts");
  std::vector<int> memberOf(facts.size(), -1);
  for (size_t g = 0; g < groups.size(); ++g) {
    double sum = 0;
    for (int f : groups[g].facts) {
      if (f < 0 || static_cast<size_t>(f) >= facts.size())
        throw ModelError("ground program: group " + std::to_string(g) + " ('" + groups[g].name + "') lists fact " +
                         std::to_string(f) + " of " + std::to_string(facts.size()));
      if (memberOf[static_cast<size_t>(f)] >= 0)
        throw ModelError("ground program: fact '" + facts[static_cast<size_t>(f)].name + "' is listed twice in groups");
      memberOf[static_cast<size_t>(f)] = static_cast<int>(g);
      if (facts[static_cast<size_t>(f)].group != static_cast<int>(g))
        throw ModelError("ground program: fact '" + facts[static_cast<size_t>(f)].name + "' is in group " +
                         std::to_string(g) + " but says group " + std::to_string(facts[static_cast<size_t>(f)].group));
      sum += facts[static_cast<size_t>(f)].probability;
    }
    if (sum > 1.0 + 1e-9) {
      std::ostringstream os;
      os << "ground program: the probabilities of annotated disjunction '" << groups[g].name << "' sum to " << sum
         << ", above 1";
      throw ModelError(os.str());
    }
  }
  for (size_t f = 0; f < facts.size(); ++f)
    if (facts[f].group >= 0 && memberOf[f] != facts[f].group)
      throw ModelError("ground program: fact '" + facts[f].name + "' says group " + std::to_string(facts[f].group) +
                       " but that group does not list it");
  for (const Query& q : queries) checkLiteral(*this, q.literal, nodes.size(), ("query " + q.name).c_str());
  for (const EvidenceItem& e : evidence) checkLiteral(*this, e.literal, nodes.size(), "evidence");
}

void GroundProgram::print(std::ostream& out) const {
  for (size_t i = 0; i < nodes.size(); ++i) {
    const GroundNode& n = nodes[i];
    out << i << ": ";
    switch (n.kind) {
      case GroundNode::Kind::True:
        out << "true";
        break;
      case GroundNode::Kind::Fact: {
        out << "fact";
        if (n.fact >= 0 && static_cast<size_t>(n.fact) < facts.size()) {
          const ProbabilisticFact& f = facts[static_cast<size_t>(n.fact)];
          out << ' ' << n.fact << ' ' << f.probability << "::" << f.name;
          if (f.group >= 0) out << " [group " << f.group << ']';
        } else {
          out << " ?" << n.fact;
        }
        break;
      }
      case GroundNode::Kind::And:
      case GroundNode::Kind::Or: {
        out << (n.kind == GroundNode::Kind::And ? "and(" : "or(");
        for (size_t c = 0; c < n.children.size(); ++c) out << (c ? ", " : "") << literalText(n.children[c]);
        out << ')';
        if (!n.name.empty()) out << ' ' << n.name;
        break;
      }
    }
    out << '\n';
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    out << "group " << g << ' ' << groups[g].name << ':';
    for (int f : groups[g].facts) out << ' ' << f;
    out << '\n';
  }
  for (const Query& q : queries) out << "query " << q.name << " = " << literalText(q.literal) << '\n';
  for (const EvidenceItem& e : evidence)
    out << "evidence " << literalText(e.literal) << ' ' << (e.value ? "true" : "false") << '\n';
}

std::vector<char> nodeValues(const GroundProgram& program, const std::vector<char>& factTrue) {
  if (factTrue.size() != program.facts.size())
    throw ModelError("ground program: a world assigns " + std::to_string(factTrue.size()) + " facts, the program has " +
                     std::to_string(program.facts.size()));
  std::vector<char> value(program.nodes.size(), 0);
  for (size_t i = 0; i < program.nodes.size(); ++i) {
    const GroundNode& n = program.nodes[i];
    switch (n.kind) {
      case GroundNode::Kind::True:
        value[i] = 1;
        break;
      case GroundNode::Kind::Fact:
        value[i] = factTrue[static_cast<size_t>(n.fact)] != 0;
        break;
      case GroundNode::Kind::And:
        value[i] = std::all_of(n.children.begin(), n.children.end(), [&](Literal c) { return literalHolds(value, c); });
        break;
      case GroundNode::Kind::Or:
        value[i] = std::any_of(n.children.begin(), n.children.end(), [&](Literal c) { return literalHolds(value, c); });
        break;
    }
  }
  return value;
}

double worldLogProbability(const GroundProgram& program, const std::vector<char>& factTrue) {
  if (factTrue.size() != program.facts.size())
    throw ModelError("ground program: a world assigns " + std::to_string(factTrue.size()) + " facts, the program has " +
                     std::to_string(program.facts.size()));
  double logP = 0;
  for (size_t f = 0; f < program.facts.size(); ++f) {
    if (program.facts[f].group >= 0) continue;
    const double p = program.facts[f].probability;
    logP += std::log(factTrue[f] ? p : 1.0 - p);
  }
  for (const ChoiceGroup& g : program.groups) {
    int chosen = -1;
    double sum = 0;
    for (int m : g.facts) {
      sum += program.facts[static_cast<size_t>(m)].probability;
      if (!factTrue[static_cast<size_t>(m)]) continue;
      if (chosen >= 0) return -std::numeric_limits<double>::infinity();
      chosen = m;
    }
    const double none = sum >= 1.0 - kChoiceMassTolerance ? 0.0 : 1.0 - sum;
    logP += std::log(chosen >= 0 ? program.facts[static_cast<size_t>(chosen)].probability : none);
  }
  return logP;
}

std::vector<char> sampleWorld(const GroundProgram& program, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<char> world(program.facts.size(), 0);
  for (size_t f = 0; f < program.facts.size(); ++f)
    if (program.facts[f].group < 0) world[f] = unit(rng) < program.facts[f].probability;
  for (const ChoiceGroup& g : program.groups) {
    double u = unit(rng);
    for (int m : g.facts) {
      const double p = program.facts[static_cast<size_t>(m)].probability;
      if (u < p) {
        world[static_cast<size_t>(m)] = 1;
        break;
      }
      u -= p;
    }
  }
  return world;
}

}  // namespace semap::logic
