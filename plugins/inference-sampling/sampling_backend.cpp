#include "sampling_backend.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "semap/core/error.hpp"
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
  std::vector<uint32_t> residual;  // slot << 1 | negated: must be true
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
          "Monte Carlo over possible worlds (64 per word), evidence by rejection or likelihood weighting, with standard errors"};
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
      ParamSpec::choice("method", "auto", {"auto", "rejection", "likelihood"},
                        "evidence handling: rejection of worlds that violate it, or likelihood weighting that clamps "
                        "the facts the evidence decides and rejects on the rest (auto = likelihood)"),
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

InferenceResult SamplingBackend::marginals(const std::vector<EvidenceItem>& evidence, bool useProgramEvidence) {
  if (!prepared_) throw Error("sampling inference: marginals() called before prepare()");
  const auto& gp = program_;
  const size_t nn = gp.nodes.size();
  const std::vector<EvidenceItem>& used = (evidence.empty() && useProgramEvidence) ? gp.evidence : evidence;
  for (const EvidenceItem& e : used)
    if (e.literal == 0 || static_cast<size_t>(logic::nodeOf(e.literal)) >= nn)
      throw ModelError("sampling inference: evidence literal " + std::to_string(e.literal) +
                       " is not a node of the prepared program");
  const std::string& method = params_.getString("method");
  const bool clamp = method != "rejection";

  auto impossible = [&]() {
    return ModelError("sampling inference: the evidence has probability 0 (it contradicts itself or a fact of "
                      "probability 0 or 1)");
  };

  // ---- evidence: clamp what it decides, keep the rest as constraints ----
  std::vector<int8_t> required(nn, -1);
  std::vector<int8_t> clamped(gp.facts.size(), -1);
  std::vector<Literal> residual;
  if (clamp) {
    std::vector<Literal> stack;
    for (const EvidenceItem& e : used) stack.push_back(e.value ? e.literal : -e.literal);
    while (!stack.empty()) {
      const Literal l = stack.back();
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
            for (Literal c : node.children) stack.push_back(c);
          else
            residual.push_back(l);
          break;
        case GroundNode::Kind::Or:
          if (!v)
            for (Literal c : node.children) stack.push_back(-c);
          else
            residual.push_back(l);
          break;
      }
    }
  } else {
    for (const EvidenceItem& e : used) residual.push_back(e.value ? e.literal : -e.literal);
  }

  // the weight of the clamped facts (constant over all samples)
  double weight = 1.0;
  for (size_t f = 0; f < gp.facts.size(); ++f)
    if (clamped[f] >= 0 && gp.facts[f].group < 0) weight *= clamped[f] ? gp.facts[f].probability : 1 - gp.facts[f].probability;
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
      weight *= gp.facts[static_cast<size_t>(groupTrue[g])].probability;
    } else {
      groupMass[g] = std::max(0.0, 1.0 - falseMass);
      weight *= groupMass[g];
    }
  }
  if (!(weight > 0)) throw impossible();

  // ---- the relevant nodes ----
  std::vector<char> need(nn, 0);
  for (const auto& q : gp.queries) need[static_cast<size_t>(logic::nodeOf(q.literal))] = 1;
  for (Literal l : residual) need[static_cast<size_t>(logic::nodeOf(l))] = 1;
  for (size_t i = nn; i-- > 1;) {
    if (!need[i]) continue;
    for (Literal c : gp.nodes[i].children) need[static_cast<size_t>(logic::nodeOf(c))] = 1;
  }
  Plan plan;
  std::vector<uint32_t> slotOf(nn, 0);  // node 0 (True) -> slot 0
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
      if (clamped[f] >= 0 || (g >= 0 && groupTrue[static_cast<size_t>(g)] >= 0)) {
        plan.constSlot.push_back(slotOf[i]);
        plan.constValue.push_back(clamped[f] == 1 ? kAll : 0);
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
    double rem = groupMass[g];
    for (int m : gp.groups[g].facts) {
      if (clamped[static_cast<size_t>(m)] >= 0) continue;
      const double p = gp.facts[static_cast<size_t>(m)].probability;
      const auto node = static_cast<size_t>(logic::nodeOf(gp.factLiteral(m)));
      draw.slots.push_back(need[node] ? slotOf[node] : 0xFFFFFFFFu);
      draw.cond.push_back(thresholdOf(rem > 0 ? p / rem : 0.0));
      rem = std::max(0.0, rem - p);
    }
    plan.groups.push_back(std::move(draw));
  }
  for (Literal l : residual)
    plan.residual.push_back((slotOf[static_cast<size_t>(logic::nodeOf(l))] << 1) | (logic::isNegated(l) ? 1u : 0u));
  for (const auto& q : gp.queries)
    plan.queries.push_back((slotOf[static_cast<size_t>(logic::nodeOf(q.literal))] << 1) |
                           (logic::isNegated(q.literal) ? 1u : 0u));

  // ---- simulate, block by block, each block with its own random stream ----
  const auto samples = static_cast<uint64_t>(params_.getInt("samples"));
  const uint64_t words = (samples + 63) / 64;
  const uint64_t blocks = (words + kWordsPerBlock - 1) / kWordsPerBlock;
  const size_t nq = gp.queries.size();
  std::vector<uint64_t> accepted(blocks, 0);
  std::vector<uint64_t> hits(blocks * nq, 0);
  const Seeder seeder(seed_);
  parallel::forEach(0, blocks, [&](size_t b) {
    Rng rng = seeder.stream("sampling", b);
    std::vector<uint64_t> val(slots, 0);
    val[0] = kAll;
    for (size_t i = 0; i < plan.constSlot.size(); ++i) val[plan.constSlot[i]] = plan.constValue[i];
    uint64_t acc = 0;
    std::vector<uint64_t> h(nq, 0);
    const uint64_t firstWord = b * kWordsPerBlock;
    const uint64_t lastWord = std::min<uint64_t>(words, firstWord + kWordsPerBlock);
    for (uint64_t w = firstWord; w < lastWord; ++w) {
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
      uint64_t mask = kAll;
      if (w == words - 1 && samples % 64) mask = (uint64_t{1} << (samples % 64)) - 1;
      for (uint32_t r : plan.residual) mask &= readSlot(val, r);
      acc += static_cast<uint64_t>(__builtin_popcountll(mask));
      for (size_t q = 0; q < nq; ++q) h[q] += static_cast<uint64_t>(__builtin_popcountll(mask & readSlot(val, plan.queries[q])));
    }
    accepted[b] = acc;
    for (size_t q = 0; q < nq; ++q) hits[b * nq + q] = h[q];
  });

  uint64_t n = 0;
  for (uint64_t a : accepted) n += a;
  if (n == 0) {
    std::ostringstream os;
    os << "sampling inference: none of " << samples
       << " sampled worlds satisfied the evidence (its probability is 0 or below about 1/" << samples
       << "); raise samples or use the exact backend";
    throw ModelError(os.str());
  }
  InferenceResult result;
  result.samples = n;
  result.evidenceProbability = weight * static_cast<double>(n) / static_cast<double>(samples);
  const auto dn = static_cast<double>(n);
  for (size_t q = 0; q < nq; ++q) {
    uint64_t k = 0;
    for (uint64_t b = 0; b < blocks; ++b) k += hits[b * nq + q];
    const double p = static_cast<double>(k) / dn;
    // Laplace-smoothed standard error: never 0 after finitely many samples
    const double ps = (static_cast<double>(k) + 1) / (dn + 2);
    result.marginals.push_back(Marginal{gp.queries[q].name, p, std::sqrt(ps * (1 - ps) / dn)});
  }
  return result;
}

}  // namespace semap::inference
