#include "sampling_backend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "semap/core/error.hpp"
#include "semap/core/log.hpp"
#include "semap/core/parallel.hpp"
#include "semap/core/seeder.hpp"

namespace semap::inference {

using logic::EvidenceItem;
using logic::GroundNode;
using logic::Literal;

namespace {

constexpr size_t kWordsPerBlock = 16;  // 1024 worlds per block (and per random stream)
constexpr uint64_t kAll = ~uint64_t{0};

// P(x) as a 64-bit threshold: a uniform 64-bit u is below it with probability p.
struct Threshold {
  uint64_t bits = 0;
  bool always = false;  // p >= 1
};

Threshold thresholdOf(double p) {
  Threshold t;
  if (!(p > 0)) return t;
  if (p >= 1) {
    t.always = true;
    return t;
  }
  t.bits = static_cast<uint64_t>(std::ldexp(p, 64));
  return t;
}

// 64 independent Bernoulli(p) bits: the lanes compare uniform 64-bit numbers,
// drawn one bit plane at a time from the top, with p's binary expansion and
// stop as soon as every lane is decided (about 8 draws on average).
uint64_t bernoulliWord(const Threshold& t, Rng& rng) {
  if (t.always) return kAll;
  if (t.bits == 0) return 0;
  uint64_t result = 0, undecided = kAll;
  for (int bit = 63; bit >= 0 && undecided; --bit) {
    const uint64_t r = rng();
    if ((t.bits >> bit) & 1u) {
      result |= undecided & ~r;
      undecided &= r;
    } else {
      undecided &= ~r;
    }
  }
  return result;
}

// A compact, evidence-specific program to simulate: the relevant nodes in
// increasing order with children as positions into the value array.
struct Plan {
  // value array layout: 0 = constant all-ones (the True node), then one slot per swept node
  struct Op {
    GroundNode::Kind kind;
    uint32_t begin, end;  // into childSlots
  };
  std::vector<Op> ops;                 // for slots 1..; Fact ops are filled by the fact sampler
  std::vector<uint32_t> childSlots;    // slot << 1 | negated
  std::vector<uint32_t> factSlot;      // independent sampled facts: slot
  std::vector<Threshold> factThresh;   // ... and their thresholds
  std::vector<uint32_t> constSlot;     // clamped facts: slot
  std::vector<uint64_t> constValue;    // ... and their word
  struct GroupDraw {
    std::vector<uint32_t> slots;  // slot per sampled member (UINT32_MAX: member not needed)
    std::vector<Threshold> cond;  // conditional probabilities along the chain
  };
  std::vector<GroupDraw> groups;
  std::vector<uint32_t> queries;   // slot << 1 | negated
};

inline uint64_t readSlot(const std::vector<uint64_t>& v, uint32_t ref) {
  const uint64_t w = v[ref >> 1];
  return (ref & 1u) ? ~w : w;
}

}  // namespace

SamplingBackend::SamplingBackend() { params_ = ParamSet(parameters()); }

PluginInfo SamplingBackend::info() const {
  return {"sampling", Category::Inference, "1.0",
          "Monte Carlo over possible worlds (64 per word), evidence by rejection or (Rao-Blackwellised) likelihood weighting, with standard errors"};
}

Capabilities SamplingBackend::capabilities() const {
  Capabilities c;
  c.exact = false;
  c.evidence = true;
  c.incremental = true;
  c.deterministic = true;
  c.parallel = true;
  return c;
}

std::vector<ParamSpec> SamplingBackend::parameters() const {
  return {
      ParamSpec::integer("samples", 20000, 64, 1e12, "possible worlds drawn per marginals() call"),
      ParamSpec::choice("method", "auto", {"auto", "rejection", "likelihood", "weighting"},
                        "evidence handling: rejection of worlds that violate it; likelihood clamps the facts the "
                        "evidence decides and rejects on the rest; weighting also integrates out each evidence "
                        "atom's private facts (noisy-or causes) and weights every world by the exact probability "
                        "of the evidence given the rest, per independent component (auto = weighting)"),
      ParamSpec::real("min_ess", 10, 1, std::nullopt,
                      "the least effective sample size of the worlds behind a query; below it the sampler draws "
                      "again with 4x the worlds, up to samples x max_growth, then refuses (PrecisionError)"),
      ParamSpec::integer("max_growth", 16, 1, 1e6,
                         "how far a call may grow its sample when min_ess is not reached: at most samples x "
                         "max_growth worlds in one draw (1 = refuse at once)"),
  };
}

void SamplingBackend::configure(const ParamSet& params) { Plugin::configure(params); }

void SamplingBackend::prepare(const logic::GroundProgram& program) {
  prepared_ = false;
  program.validate();
  program_ = program;
  prepared_ = true;
}

void SamplingBackend::setProbabilities(const std::vector<logic::ProbabilityUpdate>& updates) {
  if (!prepared_) throw Error("sampling inference: setProbabilities() called before prepare()");
  std::map<int, double> changed;
  for (const auto& u : updates) {
    if (u.fact < 0 || static_cast<size_t>(u.fact) >= program_.facts.size())
      throw ModelError("sampling inference: no fact " + std::to_string(u.fact) + " (the program has " +
                       std::to_string(program_.facts.size()) + ")");
    if (!(u.probability >= 0.0 && u.probability <= 1.0))
      throw ModelError("sampling inference: probability " + std::to_string(u.probability) + " for fact '" +
                       program_.facts[static_cast<size_t>(u.fact)].name + "' is outside [0, 1]");
    changed[u.fact] = u.probability;
  }
  for (const auto& [f, p] : changed) {
    const int g = program_.facts[static_cast<size_t>(f)].group;
    if (g < 0) continue;
    double sum = 0;
    for (int m : program_.groups[static_cast<size_t>(g)].facts) {
      auto c = changed.find(m);
      sum += c != changed.end() ? c->second : program_.facts[static_cast<size_t>(m)].probability;
    }
    if (sum > 1.0 + 1e-9) {
      std::ostringstream os;
      os << "sampling inference: new probabilities of annotated disjunction '"
         << program_.groups[static_cast<size_t>(g)].name << "' sum to " << sum << ", above 1";
      throw ModelError(os.str());
    }
  }
  for (const auto& [f, p] : changed) program_.facts[static_cast<size_t>(f)].probability = p;
}

namespace {

constexpr int32_t kNoOwner = -1;
constexpr int32_t kShared = -2;  // in the cone of a query or of more than one evidence literal
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// log(1 - exp(x)) for x <= 0, accurate at both ends (Mächler 2012).
inline double log1mexp(double x) {
  if (x == 0) return kNegInf;
  return x > -0.6931471805599453 ? std::log(-std::expm1(x)) : std::log1p(-std::exp(x));
}

// The part of one residual evidence literal that is integrated out instead of
// sampled: the And/Or nodes above its private facts (facts no query and no
// other evidence literal reaches), a tree over them. Evaluated per world on
// the sampled value of the rest ("upstream"): each op gives log P(node) and
// log P(not node) given the upstream values; children of a node share no
// private fact, so they are independent and products are exact.
struct WeightOp {
  bool isAnd = false;
  uint32_t upBegin = 0, upEnd = 0;  // into WeightPlan::upRefs: upstream slots, slot << 1 | negated
  uint32_t opBegin = 0, opEnd = 0;  // into WeightPlan::opRefs: earlier ops of the tree, op << 1 | negated
  double constLog = 0;    // And: sum of log P of the private-fact children; Or: sum of log P(not)
  double constOther = 0;  // log1mexp(constLog)
};
struct WeightTree {
  uint32_t opBegin = 0, opEnd = 0;  // into WeightPlan::ops; the last op is the evidence node
  bool rootNegated = false;         // the evidence requires the node false
  uint32_t component = 0;
};
struct WeightPlan {
  std::vector<WeightOp> ops;
  std::vector<uint32_t> upRefs;
  std::vector<uint32_t> opRefs;
  std::vector<WeightTree> trees;
};

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) {
    for (size_t i = 0; i < n; ++i) parent[i] = static_cast<uint32_t>(i);
  }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Per block and evidence component: log-weights relative to the block's
// largest, summed (S1 = sum w, S2 = sum w^2, per query sum w q and sum w^2 q).
struct ComponentSums {
  double maxLog = kNegInf;
  double s1 = 0, s2 = 0;
};

}  // namespace

InferenceResult SamplingBackend::marginals(const std::vector<EvidenceItem>& evidence, bool useProgramEvidence) {
  if (!prepared_) throw Error("sampling inference: marginals() called before prepare()");
  const auto base = static_cast<uint64_t>(params_.getInt("samples"));
  const uint64_t most = base * static_cast<uint64_t>(params_.getInt("max_growth"));
  for (uint64_t samples = base;; samples = std::min(most, samples * 4)) {
    try {
      return estimate(evidence, useProgramEvidence, samples);
    } catch (const PrecisionError& e) {
      if (samples >= most) {
        if (most == base) throw;
        throw PrecisionError(std::string(e.what()) + " (grown from samples = " + std::to_string(base) +
                             " up to max_growth = " + std::to_string(most / base) + " times that)");
      }
      log::debug("{}; drawing {} worlds", e.what(), std::min(most, samples * 4));
    }
  }
}

InferenceResult SamplingBackend::estimate(const std::vector<EvidenceItem>& evidence, bool useProgramEvidence,
                                          uint64_t samples) {
  const auto& gp = program_;
  const size_t nn = gp.nodes.size();
  const std::vector<EvidenceItem>& used = (evidence.empty() && useProgramEvidence) ? gp.evidence : evidence;
  for (const EvidenceItem& e : used)
    if (e.literal == 0 || static_cast<size_t>(logic::nodeOf(e.literal)) >= nn)
      throw ModelError("sampling inference: evidence literal " + std::to_string(e.literal) +
                       " is not a node of the prepared program");
  const std::string& method = params_.getString("method");
  const bool clamp = method != "rejection";
  const bool weighting = method == "auto" || method == "weighting";

  auto impossible = [&]() {
    return ImpossibleEvidence(
        "sampling inference: the evidence has probability 0 (it contradicts itself or a fact of "
        "probability 0 or 1)");
  };

  // ---- evidence: clamp what it decides, keep the rest as constraints ----
  std::vector<int8_t> required(nn, -1);
  std::vector<int8_t> clamped(gp.facts.size(), -1);
  std::vector<Literal> residual;
  std::vector<size_t> residualOrigin;  // the evidence item each residual literal comes from
  if (clamp) {
    std::vector<std::pair<Literal, size_t>> stack;
    for (size_t i = used.size(); i-- > 0;) stack.emplace_back(used[i].value ? used[i].literal : -used[i].literal, i);
    while (!stack.empty()) {
      const auto [l, origin] = stack.back();
      stack.pop_back();
      const auto n = static_cast<size_t>(logic::nodeOf(l));
      const int8_t v = logic::isNegated(l) ? 0 : 1;
      if (required[n] >= 0) {
        if (required[n] != v) throw impossible();
        continue;
      }
      required[n] = v;
      const GroundNode& node = gp.nodes[n];
      switch (node.kind) {
        case GroundNode::Kind::True:
          if (!v) throw impossible();
          break;
        case GroundNode::Kind::Fact:
          clamped[static_cast<size_t>(node.fact)] = v;
          break;
        case GroundNode::Kind::And:
          if (v)
            for (Literal c : node.children) stack.emplace_back(c, origin);
          else {
            residual.push_back(l);
            residualOrigin.push_back(origin);
          }
          break;
        case GroundNode::Kind::Or:
          if (!v)
            for (Literal c : node.children) stack.emplace_back(-c, origin);
          else {
            residual.push_back(l);
            residualOrigin.push_back(origin);
          }
          break;
      }
    }
  } else {
    for (size_t i = 0; i < used.size(); ++i) {
      residual.push_back(used[i].value ? used[i].literal : -used[i].literal);
      residualOrigin.push_back(i);
    }
  }

  // the weight of the clamped facts (constant over all samples), as a log:
  // a product of a thousand halves is below the double range (audit Q)
  double logWeight = 0.0;
  for (size_t f = 0; f < gp.facts.size(); ++f)
    if (clamped[f] >= 0 && gp.facts[f].group < 0)
      logWeight += clamped[f] ? std::log(gp.facts[f].probability) : std::log1p(-gp.facts[f].probability);
  std::vector<int> groupTrue(gp.groups.size(), -1);
  std::vector<double> groupMass(gp.groups.size(), 1.0);  // mass left for the unclamped members
  for (size_t g = 0; g < gp.groups.size(); ++g) {
    int trues = 0;
    double falseMass = 0;
    for (int m : gp.groups[g].facts) {
      if (clamped[static_cast<size_t>(m)] == 1) {
        ++trues;
        groupTrue[g] = m;
      } else if (clamped[static_cast<size_t>(m)] == 0) {
        falseMass += gp.facts[static_cast<size_t>(m)].probability;
      }
    }
    if (trues > 1) throw impossible();
    if (trues == 1) {
      logWeight += std::log(gp.facts[static_cast<size_t>(groupTrue[g])].probability);
    } else {
      groupMass[g] = 1.0 - falseMass > logic::choiceMassTolerance(gp.groups[g].facts.size()) ? 1.0 - falseMass : 0.0;
      logWeight += std::log(groupMass[g]);
    }
  }
  if (!(logWeight > kNegInf)) throw impossible();
  auto isConstantFact = [&](size_t f) {
    const int g = gp.facts[f].group;
    return clamped[f] >= 0 || (g >= 0 && groupTrue[static_cast<size_t>(g)] >= 0);
  };

  // ---- weighting: which residual literals have a private, read-once part ----
  const size_t nr = residual.size();
  std::vector<char> weightedResidual(nr, 0);
  std::vector<int32_t> owner;
  std::vector<char> integrated;  // node is integrated out (private to a weighted residual)
  if (weighting && nr > 0) {
    owner.assign(nn, kNoOwner);
    auto mark = [&](size_t node, int32_t id) {
      if (owner[node] == kNoOwner)
        owner[node] = id;
      else if (owner[node] != id)
        owner[node] = kShared;
    };
    for (const auto& q : gp.queries) mark(static_cast<size_t>(logic::nodeOf(q.literal)), kShared);
    for (size_t r = 0; r < nr; ++r) mark(static_cast<size_t>(logic::nodeOf(residual[r])), static_cast<int32_t>(r));
    for (size_t i = nn; i-- > 1;) {
      if (owner[i] == kNoOwner) continue;
      for (Literal c : gp.nodes[i].children) mark(static_cast<size_t>(logic::nodeOf(c)), owner[i]);
    }
    // pd: owned by one residual and depending on one of its private facts
    std::vector<char> pd(nn, 0);
    for (size_t i = 1; i < nn; ++i) {
      if (owner[i] < 0) continue;
      const GroundNode& node = gp.nodes[i];
      if (node.kind == GroundNode::Kind::Fact) {
        const auto f = static_cast<size_t>(node.fact);
        pd[i] = gp.facts[f].group < 0 && clamped[f] < 0;
      } else if (node.kind != GroundNode::Kind::True) {
        for (Literal c : node.children) pd[i] = pd[i] || pd[static_cast<size_t>(logic::nodeOf(c))];
      }
    }
    // read-once: every pd node is reached from its residual along one path only
    std::vector<uint8_t> paths(nn, 0);
    for (size_t r = 0; r < nr; ++r) {
      const auto n = static_cast<size_t>(logic::nodeOf(residual[r]));
      if (pd[n] && owner[n] == static_cast<int32_t>(r)) paths[n] = 1;
    }
    for (size_t i = nn; i-- > 1;) {
      if (!pd[i] || paths[i] == 0) continue;
      for (Literal c : gp.nodes[i].children) {
        const auto cn = static_cast<size_t>(logic::nodeOf(c));
        if (pd[cn]) paths[cn] = static_cast<uint8_t>(std::min(2, paths[cn] + paths[i]));
      }
    }
    std::vector<char> readOnce(nr, 1);
    for (size_t i = 1; i < nn; ++i)
      if (pd[i] && paths[i] != 1) readOnce[static_cast<size_t>(owner[i])] = 0;
    integrated.assign(nn, 0);
    for (size_t r = 0; r < nr; ++r) {
      const auto n = static_cast<size_t>(logic::nodeOf(residual[r]));
      weightedResidual[r] = pd[n] && owner[n] == static_cast<int32_t>(r) && readOnce[r];
    }
    for (size_t i = 1; i < nn; ++i)
      if (pd[i] && weightedResidual[static_cast<size_t>(owner[i])]) integrated[i] = 1;
  }

  // ---- the relevant nodes (sampled and evaluated per world) ----
  std::vector<char> need(nn, 0);
  for (const auto& q : gp.queries) need[static_cast<size_t>(logic::nodeOf(q.literal))] = 1;
  for (size_t r = 0; r < nr; ++r) {
    if (!weightedResidual[r]) need[static_cast<size_t>(logic::nodeOf(residual[r]))] = 1;
  }
  if (!integrated.empty())
    for (size_t i = 1; i < nn; ++i) {
      if (!integrated[i]) continue;
      for (Literal c : gp.nodes[i].children) {
        const auto cn = static_cast<size_t>(logic::nodeOf(c));
        if (!integrated[cn]) need[cn] = 1;  // an upstream parent of the integrated part
      }
    }
  for (size_t i = nn; i-- > 1;) {
    if (!need[i]) continue;
    for (Literal c : gp.nodes[i].children) need[static_cast<size_t>(logic::nodeOf(c))] = 1;
  }
  Plan plan;
  std::vector<uint32_t> slotOf(nn, 0);  // node 0 (True) -> slot 0
  std::vector<char> constantNode(nn, 0);
  constantNode[0] = 1;
  uint32_t slots = 1;
  plan.ops.push_back(Plan::Op{GroundNode::Kind::True, 0, 0});
  std::vector<char> groupNeeded(gp.groups.size(), 0);
  for (size_t i = 1; i < nn; ++i) {
    if (!need[i]) continue;
    const GroundNode& node = gp.nodes[i];
    slotOf[i] = slots++;
    Plan::Op op{node.kind, static_cast<uint32_t>(plan.childSlots.size()), 0};
    if (node.kind == GroundNode::Kind::And || node.kind == GroundNode::Kind::Or) {
      for (Literal c : node.children)
        plan.childSlots.push_back((slotOf[static_cast<size_t>(logic::nodeOf(c))] << 1) | (logic::isNegated(c) ? 1u : 0u));
    } else if (node.kind == GroundNode::Kind::Fact) {
      const auto f = static_cast<size_t>(node.fact);
      const int g = gp.facts[f].group;
      if (isConstantFact(f)) {
        plan.constSlot.push_back(slotOf[i]);
        plan.constValue.push_back(clamped[f] == 1 ? kAll : 0);
        constantNode[i] = 1;
      } else if (g < 0) {
        plan.factSlot.push_back(slotOf[i]);
        plan.factThresh.push_back(thresholdOf(gp.facts[f].probability));
      } else {
        groupNeeded[static_cast<size_t>(g)] = 1;
      }
    }
    op.end = static_cast<uint32_t>(plan.childSlots.size());
    plan.ops.push_back(op);
  }
  for (size_t g = 0; g < gp.groups.size(); ++g) {
    if (!groupNeeded[g]) continue;
    Plan::GroupDraw draw;
    std::vector<double> p;
    for (int m : gp.groups[g].facts) {
      if (clamped[static_cast<size_t>(m)] >= 0) continue;
      p.push_back(gp.facts[static_cast<size_t>(m)].probability);
      const auto node = static_cast<size_t>(logic::nodeOf(gp.factLiteral(m)));
      draw.slots.push_back(need[node] ? slotOf[node] : 0xFFFFFFFFu);
    }
    for (const auto& w : logic::chainWeights(p, groupMass[g])) draw.cond.push_back(thresholdOf(w.pTrue));
    plan.groups.push_back(std::move(draw));
  }
  auto slotRef = [&](Literal l) {
    return (slotOf[static_cast<size_t>(logic::nodeOf(l))] << 1) | (logic::isNegated(l) ? 1u : 0u);
  };

  // ---- independent components (weighting): queries see only their own component's evidence ----
  // Sampled variables that share no node are independent, so P(q | e) = P(q | the evidence of q's
  // component); each component gets its own weights, and its own effective sample size.
  UnionFind uf(nn);
  if (weighting) {
    for (size_t i = 1; i < nn; ++i) {
      if (!need[i] || constantNode[i]) continue;
      for (Literal c : gp.nodes[i].children) {
        const auto cn = static_cast<size_t>(logic::nodeOf(c));
        if (!constantNode[cn]) uf.unite(static_cast<uint32_t>(i), static_cast<uint32_t>(cn));
      }
    }
    for (size_t g = 0; g < gp.groups.size(); ++g) {
      if (!groupNeeded[g]) continue;
      int first = -1;
      for (int m : gp.groups[g].facts) {
        const auto node = static_cast<size_t>(logic::nodeOf(gp.factLiteral(m)));
        if (!need[node] || constantNode[node]) continue;
        if (first < 0)
          first = static_cast<int>(node);
        else
          uf.unite(static_cast<uint32_t>(first), static_cast<uint32_t>(node));
      }
    }
    for (size_t i = 1; i < nn; ++i) {
      if (integrated.empty() || !integrated[i]) continue;
      for (Literal c : gp.nodes[i].children) {
        const auto cn = static_cast<size_t>(logic::nodeOf(c));
        if (!constantNode[cn]) uf.unite(static_cast<uint32_t>(i), static_cast<uint32_t>(cn));
      }
    }
  }
  // evidence components, numbered in order of first appearance
  std::map<uint32_t, uint32_t> componentIndex;
  std::vector<uint32_t> residualComponent(nr, 0);
  for (size_t r = 0; r < nr; ++r) {
    const uint32_t root = weighting ? uf.find(static_cast<uint32_t>(logic::nodeOf(residual[r]))) : 0;
    auto [it, fresh] = componentIndex.emplace(root, static_cast<uint32_t>(componentIndex.size()));
    (void)fresh;
    residualComponent[r] = it->second;
  }
  const size_t ne = componentIndex.size();
  const size_t nq = gp.queries.size();
  std::vector<int32_t> queryComponent(nq, -1);  // -1: no evidence reaches the query
  for (size_t q = 0; q < nq; ++q) {
    const uint32_t root = weighting ? uf.find(static_cast<uint32_t>(logic::nodeOf(gp.queries[q].literal))) : 0;
    auto it = componentIndex.find(root);
    if (it != componentIndex.end()) queryComponent[q] = static_cast<int32_t>(it->second);
  }
  std::vector<char> componentWeighted(ne, 0);
  std::vector<uint32_t> rejectSlot, rejectComponent;  // residual literals checked per world
  for (size_t r = 0; r < nr; ++r) {
    if (weightedResidual[r]) {
      componentWeighted[residualComponent[r]] = 1;
      continue;
    }
    rejectSlot.push_back(slotRef(residual[r]));
    rejectComponent.push_back(residualComponent[r]);
  }

  // ---- the integrated parts as trees of weight ops ----
  WeightPlan wplan;
  {
    std::vector<uint32_t> opOf(nn, 0);
    for (size_t r = 0; r < nr; ++r) {
      if (!weightedResidual[r]) continue;
      WeightTree tree;
      tree.opBegin = static_cast<uint32_t>(wplan.ops.size());
      tree.component = residualComponent[r];
      const auto rootNode = static_cast<size_t>(logic::nodeOf(residual[r]));
      tree.rootNegated = logic::isNegated(residual[r]);
      // the tree's nodes, children first (node indices increase from children to parents)
      std::vector<size_t> members;
      std::vector<size_t> stack{rootNode};
      while (!stack.empty()) {
        const size_t n = stack.back();
        stack.pop_back();
        if (gp.nodes[n].kind == GroundNode::Kind::Fact) continue;
        members.push_back(n);
        for (Literal c : gp.nodes[n].children) {
          const auto cn = static_cast<size_t>(logic::nodeOf(c));
          if (integrated[cn]) stack.push_back(cn);
        }
      }
      std::sort(members.begin(), members.end());
      for (size_t n : members) {
        const GroundNode& node = gp.nodes[n];
        WeightOp op;
        op.isAnd = node.kind == GroundNode::Kind::And;
        op.upBegin = static_cast<uint32_t>(wplan.upRefs.size());
        op.opBegin = static_cast<uint32_t>(wplan.opRefs.size());
        for (Literal c : node.children) {
          const auto cn = static_cast<size_t>(logic::nodeOf(c));
          const bool neg = logic::isNegated(c);
          if (!integrated[cn]) {
            wplan.upRefs.push_back(slotRef(c));
          } else if (gp.nodes[cn].kind == GroundNode::Kind::Fact) {
            const double p = gp.facts[static_cast<size_t>(gp.nodes[cn].fact)].probability;
            const double lp = std::log(p), lq = std::log1p(-p);
            // And multiplies P(child); Or multiplies P(not child)
            op.constLog += op.isAnd ? (neg ? lq : lp) : (neg ? lp : lq);
          } else {
            wplan.opRefs.push_back((opOf[cn] << 1) | (neg ? 1u : 0u));
          }
        }
        op.upEnd = static_cast<uint32_t>(wplan.upRefs.size());
        op.opEnd = static_cast<uint32_t>(wplan.opRefs.size());
        op.constOther = log1mexp(op.constLog);
        opOf[n] = static_cast<uint32_t>(wplan.ops.size() - tree.opBegin);
        wplan.ops.push_back(op);
      }
      tree.opEnd = static_cast<uint32_t>(wplan.ops.size());
      wplan.trees.push_back(tree);
    }
  }
  for (const auto& q : gp.queries) plan.queries.push_back(slotRef(q.literal));
  size_t maxTreeOps = 0;
  for (const auto& t : wplan.trees) maxTreeOps = std::max<size_t>(maxTreeOps, t.opEnd - t.opBegin);

  // ---- simulate, block by block, each block with its own random stream ----
  const uint64_t words = (samples + 63) / 64;
  const uint64_t blocks = (words + kWordsPerBlock - 1) / kWordsPerBlock;
  constexpr size_t kLanes = kWordsPerBlock * 64;
  std::vector<ComponentSums> sums(blocks * ne);
  std::vector<double> hitS1(blocks * nq, 0), hitS2(blocks * nq, 0);  // sum w q, sum w^2 q (per component scale)
  std::vector<uint64_t> hits(blocks * nq, 0);                        // queries without evidence: counts
  const Seeder seeder(seed_);
  parallel::forEach(0, blocks, [&](size_t b) {
    Rng rng = seeder.stream("sampling", b);
    std::vector<uint64_t> val(slots, 0);
    val[0] = kAll;
    for (size_t i = 0; i < plan.constSlot.size(); ++i) val[plan.constSlot[i]] = plan.constValue[i];
    std::vector<double> logw(ne * kLanes, 0.0);
    std::vector<uint64_t> qbits(nq * kWordsPerBlock, 0);
    std::vector<uint64_t> accept(ne, kAll);
    std::vector<double> lp(maxTreeOps * 64), lq(maxTreeOps * 64);
    const uint64_t firstWord = b * kWordsPerBlock;
    const uint64_t lastWord = std::min<uint64_t>(words, firstWord + kWordsPerBlock);
    for (uint64_t w = firstWord; w < lastWord; ++w) {
      const size_t wi = static_cast<size_t>(w - firstWord);
      for (size_t i = 0; i < plan.factSlot.size(); ++i) val[plan.factSlot[i]] = bernoulliWord(plan.factThresh[i], rng);
      for (const auto& draw : plan.groups) {
        uint64_t taken = 0;
        for (size_t k = 0; k < draw.slots.size(); ++k) {
          const uint64_t chosen = bernoulliWord(draw.cond[k], rng) & ~taken;
          taken |= chosen;
          if (draw.slots[k] != 0xFFFFFFFFu) val[draw.slots[k]] = chosen;
        }
      }
      for (uint32_t s = 1; s < slots; ++s) {
        const Plan::Op& op = plan.ops[s];
        if (op.kind == GroundNode::Kind::And) {
          uint64_t x = kAll;
          for (uint32_t k = op.begin; k < op.end; ++k) x &= readSlot(val, plan.childSlots[k]);
          val[s] = x;
        } else if (op.kind == GroundNode::Kind::Or) {
          uint64_t x = 0;
          for (uint32_t k = op.begin; k < op.end; ++k) x |= readSlot(val, plan.childSlots[k]);
          val[s] = x;
        }
      }
      uint64_t valid = kAll;
      if (w == words - 1 && samples % 64) valid = (uint64_t{1} << (samples % 64)) - 1;
      for (size_t q = 0; q < nq; ++q) qbits[q * kWordsPerBlock + wi] = valid & readSlot(val, plan.queries[q]);
      std::fill(accept.begin(), accept.end(), valid);
      for (size_t k = 0; k < rejectSlot.size(); ++k) accept[rejectComponent[k]] &= readSlot(val, rejectSlot[k]);
      for (size_t c = 0; c < ne; ++c) {
        double* lw = &logw[c * kLanes + wi * 64];
        for (int lane = 0; lane < 64; ++lane) lw[lane] = ((accept[c] >> lane) & 1u) ? 0.0 : kNegInf;
      }
      // the integrated parts: log P(evidence literal | the sampled upstream values), per world
      for (const WeightTree& tree : wplan.trees) {
        for (uint32_t k = tree.opBegin; k < tree.opEnd; ++k) {
          const WeightOp& op = wplan.ops[k];
          double* P = &lp[(k - tree.opBegin) * 64];
          double* Q = &lq[(k - tree.opBegin) * 64];
          uint64_t up = op.isAnd ? kAll : 0;
          for (uint32_t u = op.upBegin; u < op.upEnd; ++u)
            up = op.isAnd ? (up & readSlot(val, wplan.upRefs[u])) : (up | readSlot(val, wplan.upRefs[u]));
          // And: an upstream child false makes it false; Or: an upstream child true makes it true
          const uint64_t decided = op.isAnd ? ~up : up;
          const double decidedP = op.isAnd ? kNegInf : 0.0, decidedQ = op.isAnd ? 0.0 : kNegInf;
          for (int lane = 0; lane < 64; ++lane) {
            if ((decided >> lane) & 1u) {
              P[lane] = decidedP;
              Q[lane] = decidedQ;
              continue;
            }
            double s = op.constLog;
            for (uint32_t o = op.opBegin; o < op.opEnd; ++o) {
              const uint32_t ref = wplan.opRefs[o];
              const size_t at = (ref >> 1) * 64 + static_cast<size_t>(lane);
              // And sums log P(child), Or sums log P(not child); a negated child swaps them
              const bool useP = op.isAnd != ((ref & 1u) != 0);
              s += useP ? lp[at] : lq[at];
            }
            const double other = op.opBegin == op.opEnd ? op.constOther : log1mexp(s);
            P[lane] = op.isAnd ? s : other;
            Q[lane] = op.isAnd ? other : s;
          }
        }
        const size_t root = (tree.opEnd - 1 - tree.opBegin) * 64;
        double* lw = &logw[tree.component * kLanes + wi * 64];
        const double* f = tree.rootNegated ? &lq[root] : &lp[root];
        for (int lane = 0; lane < 64; ++lane) lw[lane] += f[lane];
      }
    }
    // fold the block: weights relative to the block's largest
    const size_t lanes = static_cast<size_t>(lastWord - firstWord) * 64;
    std::vector<double> ew(kLanes);
    for (size_t c = 0; c < ne; ++c) {
      const double* lw = &logw[c * kLanes];
      ComponentSums& cs = sums[b * ne + c];
      for (size_t i = 0; i < lanes; ++i) cs.maxLog = std::max(cs.maxLog, lw[i]);
      if (cs.maxLog == kNegInf) continue;
      for (size_t i = 0; i < lanes; ++i) {
        ew[i] = std::exp(lw[i] - cs.maxLog);
        cs.s1 += ew[i];
        cs.s2 += ew[i] * ew[i];
      }
      for (size_t q = 0; q < nq; ++q) {
        if (queryComponent[q] != static_cast<int32_t>(c)) continue;
        double a = 0, a2 = 0;
        for (size_t wi = 0; wi * 64 < lanes; ++wi)
          for (uint64_t bits = qbits[q * kWordsPerBlock + wi]; bits; bits &= bits - 1) {
            const double x = ew[wi * 64 + static_cast<size_t>(__builtin_ctzll(bits))];
            a += x;
            a2 += x * x;
          }
        hitS1[b * nq + q] = a;
        hitS2[b * nq + q] = a2;
      }
    }
    for (size_t q = 0; q < nq; ++q) {
      if (queryComponent[q] >= 0) continue;
      uint64_t k = 0;
      for (size_t wi = 0; wi * 64 < lanes; ++wi) k += static_cast<uint64_t>(__builtin_popcountll(qbits[q * kWordsPerBlock + wi]));
      hits[b * nq + q] = k;
    }
  });

  // ---- combine the blocks in order (identical for any thread count) ----
  std::vector<double> compMax(ne, kNegInf), compS1(ne, 0), compS2(ne, 0);
  for (size_t c = 0; c < ne; ++c) {
    for (uint64_t b = 0; b < blocks; ++b) compMax[c] = std::max(compMax[c], sums[b * ne + c].maxLog);
    for (uint64_t b = 0; b < blocks; ++b) {
      const ComponentSums& cs = sums[b * ne + c];
      if (cs.maxLog == kNegInf) continue;
      const double scale = std::exp(cs.maxLog - compMax[c]);
      compS1[c] += cs.s1 * scale;
      compS2[c] += cs.s2 * scale * scale;
    }
  }
  std::vector<char> componentHasQuery(ne, 0);
  for (size_t q = 0; q < nq; ++q)
    if (queryComponent[q] >= 0) componentHasQuery[static_cast<size_t>(queryComponent[q])] = 1;
  auto evidenceOf = [&](size_t c) {
    std::vector<size_t> items;
    for (size_t r = 0; r < nr; ++r)
      if (residualComponent[r] == c) items.push_back(residualOrigin[r]);
    std::sort(items.begin(), items.end());
    items.erase(std::unique(items.begin(), items.end()), items.end());
    std::ostringstream os;
    for (size_t i = 0; i < items.size() && i < 3; ++i) {
      const EvidenceItem& e = used[items[i]];
      const GroundNode& node = gp.nodes[static_cast<size_t>(logic::nodeOf(e.literal))];
      std::string name = node.kind == GroundNode::Kind::Fact ? gp.facts[static_cast<size_t>(node.fact)].name : node.name;
      if (name.empty()) name = "literal " + std::to_string(e.literal);
      const bool value = e.value != logic::isNegated(e.literal);
      os << (i ? ", " : "") << "evidence(" << name << "," << (value ? "true" : "false") << ")";
    }
    if (items.size() > 3) os << " and " << items.size() - 3 << " more";
    return os.str();
  };
  const double minEss = params_.getReal("min_ess");
  double reportedEss = static_cast<double>(samples);
  for (size_t c = 0; c < ne; ++c) {
    if (!(compS1[c] > 0)) {
      std::ostringstream os;
      os << "sampling inference: none of " << samples << " sampled worlds satisfied the evidence ("
         << evidenceOf(c) << "; its probability is 0 or below about 1/" << samples
         << "); raise samples or use the exact backend";
      throw PrecisionError(os.str());
    }
    const double ess = compS1[c] * compS1[c] / compS2[c];
    if (!componentHasQuery[c]) continue;
    reportedEss = std::min(reportedEss, ess);
    if (ess < minEss) {
      std::ostringstream os;
      os.precision(3);
      os << "sampling inference: the effective sample size for the evidence (" << evidenceOf(c) << ") is " << ess
         << " of " << samples << " worlds, below min_ess = " << minEss
         << " (the evidence is unlikely where the sampler draws worlds); raise samples, use method = weighting "
            "where it is not chosen, or use the exact backend";
      throw PrecisionError(os.str());
    }
  }
  InferenceResult result;
  result.samples = static_cast<size_t>(reportedEss);
  double logPe = logWeight;
  for (size_t c = 0; c < ne; ++c) logPe += compMax[c] + std::log(compS1[c] / static_cast<double>(samples));
  result.evidenceProbability = std::exp(logPe);
  result.logEvidenceProbability = logPe;
  const auto dsamples = static_cast<double>(samples);
  for (size_t q = 0; q < nq; ++q) {
    double p = 0, se = 0;
    const int32_t c = queryComponent[q];
    if (c < 0 || !componentWeighted[static_cast<size_t>(c)]) {
      // every world weighs the same: k of n
      double k = 0, dn = dsamples;
      if (c < 0) {
        for (uint64_t b = 0; b < blocks; ++b) k += static_cast<double>(hits[b * nq + q]);
      } else {
        for (uint64_t b = 0; b < blocks; ++b) k += hitS1[b * nq + q];  // weights are exactly 1
        dn = compS1[static_cast<size_t>(c)];
      }
      p = k / dn;
      // Laplace-smoothed standard error: never 0 after finitely many samples
      const double ps = (k + 1) / (dn + 2);
      se = std::sqrt(ps * (1 - ps) / dn);
    } else {
      const auto cc = static_cast<size_t>(c);
      double a = 0, a2 = 0;
      for (uint64_t b = 0; b < blocks; ++b) {
        const ComponentSums& cs = sums[b * ne + cc];
        if (cs.maxLog == kNegInf) continue;
        const double scale = std::exp(cs.maxLog - compMax[cc]);
        a += hitS1[b * nq + q] * scale;
        a2 += hitS2[b * nq + q] * scale * scale;
      }
      const double s1 = compS1[cc], s2 = compS2[cc];
      p = a / s1;
      // delta-method variance of the self-normalised estimate, smoothed by two
      // pseudo-worlds of one effective sample's weight (w1 = S2/S1), one with
      // the query and one without: with equal weights this is the Laplace rule
      const double w1 = s2 / s1;
      const double pt = (a + w1) / (s1 + 2 * w1);
      const double num = a2 * (1 - pt) * (1 - pt) + (s2 - a2) * pt * pt + w1 * w1 * ((1 - pt) * (1 - pt) + pt * pt);
      se = std::sqrt(std::max(0.0, num)) / (s1 + 2 * w1);
    }
    result.marginals.push_back(Marginal{gp.queries[q].name, std::min(1.0, std::max(0.0, p)), se});
  }
  return result;
}

}  // namespace semap::inference
