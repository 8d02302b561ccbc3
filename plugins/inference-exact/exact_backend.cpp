#include "exact_backend.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <new>
#include <sstream>

#include "semap/core/error.hpp"

namespace semap::inference {

using logic::EvidenceItem;
using logic::GroundNode;
using logic::Literal;

namespace {
constexpr Bdd::Ref kUncompiled = 0xFFFFFFFFu;
// Conditioned circuits kept per evidence set: learning (--lfi) asks for the
// same sets every iteration, so the cache takes up to this many, while the
// manager holds at most `cache_nodes` (kCacheNodeBudget, 16 bytes each) or twice what
// the program's own circuits need, whichever is more. Past that, a new set
// is computed and not kept: the sets cached still hit, and the rest cost
// their compilation (emptying the cache instead, as until 2026-12-22, made
// every set of a cyclic workload miss: 7-18 times the time per set, audit N)
constexpr size_t kMaxCachedEvidenceSets = 4096;
constexpr size_t kCacheNodeBudget = size_t{1} << 23;
// compiler = auto: the d-DNNF's clause visits per node of the round's budget
// and order tried (the search makes 0.8-1.2e8 visits a second on smokers,
// graphs and grids; what failed tries cost is in docs/logic.md)
constexpr size_t kDdnnfWorkPerNode = 32;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The evidence as a sorted set of literals that must hold; throws on x and -x.
std::vector<Literal> evidenceKey(const std::vector<EvidenceItem>& evidence) {
  std::vector<Literal> key;
  key.reserve(evidence.size());
  for (const EvidenceItem& e : evidence) key.push_back(e.value ? e.literal : -e.literal);
  std::sort(key.begin(), key.end());
  key.erase(std::unique(key.begin(), key.end()), key.end());
  return key;
}
}  // namespace

ExactBackend::ExactBackend() { params_ = ParamSet(parameters()); }

PluginInfo ExactBackend::info() const {
  return {"exact", Category::Inference, "1.0",
          "Exact marginals: ground program compiled to an OBDD or a d-DNNF, weighted model counting, kept for new "
          "probabilities"};
}

Capabilities ExactBackend::capabilities() const {
  Capabilities c;
  c.exact = true;
  c.evidence = true;
  c.incremental = true;
  c.deterministic = true;
  c.parallel = false;
  return c;
}

std::vector<ParamSpec> ExactBackend::parameters() const {
  return {
      ParamSpec::choice("order", "auto", {"auto", "topdown", "force", "groups", "dfs", "index"},
                        "BDD variable order: auto (race topdown, force and groups under a growing node budget, keep "
                        "the smallest), topdown (facts by the first node using them, latest first), force "
                        "(FORCE hyperedge placement from the depth-first order), groups (annotated disjunctions "
                        "on top, then topdown), dfs (first visit from the queries), index (the program's node order)"),
      ParamSpec::choice("compiler", "auto", {"auto", "obdd", "ddnnf"},
                        "knowledge compiler: obdd (bottom-up OBDD over a static variable order, `order`), ddnnf "
                        "(the program's Tseitin CNF compiled top-down into a d-DNNF by search with component "
                        "caching, as ProbLog2's -k ddnnf; one circuit per evidence set), or auto (the OBDD, and "
                        "the d-DNNF under the same growing budget once the OBDD's orders fail one)"),
      ParamSpec::choice("prefer", "obdd", {"obdd", "ddnnf"},
                        "compiler = auto: the compiler tried first in each round of the budget (ddnnf suits many "
                        "queries and evidence sets, as learning asks for: all marginals in one downward pass)"),
      ParamSpec::integer("max_nodes", 50000000, 1000, 2000000000.0,
                         "refuse (ModelError) when the BDD would grow past this many nodes (16 bytes each), or the "
                         "d-DNNF past this many (12 bytes each, and 4 per edge)"),
      ParamSpec::integer("component_cache_mb", 1024, 1, 1048576,
                         "the d-DNNF compiler: megabytes of cached components' keys, past which the cache is emptied "
                         "(same circuit, more search)"),
      ParamSpec::integer("cache_nodes", static_cast<double>(kCacheNodeBudget), 0, 2000000000.0,
                         "nodes the conditioned circuits of the evidence sets seen may keep (at least twice the "
                         "program's own); a set past it is computed each time it is asked for"),
  };
}

void ExactBackend::configure(const ParamSet& params) {
  if (params.getString("order") != "auto") parseOrderHeuristic(params.getString("order"));  // refuse a bad value now
  Plugin::configure(params);
}

void ExactBackend::prepare(const logic::GroundProgram& program) {
  prepared_ = false;
  cache_.clear();
  program.validate();
  program_ = program;
  stats_ = Stats{};
  const auto t0 = std::chrono::steady_clock::now();
  const std::string& compiler = params_.getString("compiler");
  ddnnf_ = false;
  bdd_.reset();
  circuits_.clear();
  const auto maxNodes = static_cast<size_t>(params_.getInt("max_nodes"));
  if (compiler == "ddnnf") {
    prepareDdnnf(maxNodes, SIZE_MAX);
    return;
  }
  // compiler = auto: the d-DNNF joins the race of the OBDD's orders below,
  // once a round's OBDDs have all failed (or, prefer = ddnnf, before them),
  // under the round's node budget and kDdnnfWorkPerNode clause visits a node
  // for each order tried: programs whose OBDD fits the first round (2^16
  // nodes) never meet it, and noisy-or networks under evidence, whose OBDD
  // grows exponentially, get their d-DNNF in milliseconds
  const bool raceDdnnf = compiler == "auto";
  const bool preferDdnnf = raceDdnnf && params_.getString("prefer") == "ddnnf";
  auto tryDdnnf = [&](size_t cap, size_t orders) {
    if (!raceDdnnf) return false;
    try {
      prepareDdnnf(cap, cap * kDdnnfWorkPerNode * orders);
      bdd_.reset();
      stats_.compileSeconds = secondsSince(t0) - stats_.orderSeconds;
      return true;
    } catch (const ModelError&) {  // past the round's budget: the OBDD goes on
      return false;
    } catch (const std::bad_alloc&) {  // the d-DNNF is the extra here: its memory must not fail the race
      return false;
    }
  };

  std::vector<Literal> roots;
  for (const auto& q : program_.queries) roots.push_back(q.literal);
  for (const auto& e : program_.evidence) roots.push_back(e.literal);
  const std::string& name = params_.getString("order");
  if (name != "auto" && !raceDdnnf) {
    const std::vector<int> order = factOrder(program_, roots, parseOrderHeuristic(name));
    stats_.orderSeconds = secondsSince(t0);
    build(order, roots, maxNodes);
  } else {
    // no static order wins everywhere (topdown: grids, generated chains;
    // force: the grounder's HMMs; groups: an AD selecting among many other
    // facts, as an object's location does among sensor facts): race them
    // under a node budget that grows fourfold. Under the first budget
    // (2^16 nodes) every candidate is built and the smallest circuit kept;
    // past it, the first candidate to fit wins, tried in order of how far
    // each got in the last round: trying the others too, to keep the
    // smallest, made `auto` 3-5 times the best order on the hard programs
    // (smokers_25 10.8 s against force's 2.7 s, a 5-state HMM of 200 steps
    // 72 s against 14 s), where a circuit at most 4 times the smallest
    // costs little more to evaluate
    // (a set order is the race's one candidate: it meets the d-DNNF)
    std::vector<std::vector<int>> candidates;
    if (name != "auto")
      candidates.push_back(factOrder(program_, roots, parseOrderHeuristic(name)));
    else
      for (OrderHeuristic h : {OrderHeuristic::TopDown, OrderHeuristic::Force, OrderHeuristic::GroupsFirst}) {
        std::vector<int> order = factOrder(program_, roots, h);
        if (std::find(candidates.begin(), candidates.end(), order) == candidates.end())
          candidates.push_back(std::move(order));
      }
    stats_.orderSeconds = secondsSince(t0);
    // ground nodes each candidate compiled before the budget ran out, and
    // how many more than in the round before: the candidate expected to
    // finish in the fewest rounds (nodes left / last gain) is tried first.
    // By progress alone topdown went first on HMMs and noisy-or networks,
    // where it builds the lower nodes well and blows up near the top
    std::vector<size_t> progress(candidates.size(), 0), gain(candidates.size(), 0);
    const double total = static_cast<double>(program_.nodes.size());
    auto roundsLeft = [&](size_t i) {
      return (total - static_cast<double>(progress[i])) / static_cast<double>(std::max<size_t>(gain[i], 1));
    };
    for (size_t cap = std::min<size_t>(maxNodes, size_t{1} << 16);; cap = std::min(maxNodes, cap * 4)) {
      if (preferDdnnf && tryDdnnf(cap, candidates.size())) return;
      std::vector<size_t> tryOrder(candidates.size());
      for (size_t i = 0; i < tryOrder.size(); ++i) tryOrder[i] = i;
      std::stable_sort(tryOrder.begin(), tryOrder.end(), [&](size_t a, size_t b) {
        return roundsLeft(a) != roundsLeft(b) ? roundsLeft(a) < roundsLeft(b) : progress[a] > progress[b];
      });
      // the first round is cheap: every candidate, the smallest circuit
      // kept (a later one must fit in the best size so far); later rounds
      // take the first candidate that fits
      const bool firstRound = cap == std::min<size_t>(maxNodes, size_t{1} << 16);
      int best = -1, built = -1;
      size_t bestSize = 0;
      std::string failure;
      for (size_t i : tryOrder) {
        try {
          build(candidates[i], roots, best >= 0 ? bestSize : cap);
          best = built = static_cast<int>(i);
          bestSize = bdd_->size();
          if (!firstRound) break;
        } catch (const ModelError& e) {
          built = -1;
          gain[i] = stats_.compiledNodes > progress[i] ? stats_.compiledNodes - progress[i] : 0;
          progress[i] = stats_.compiledNodes;
          failure = e.what();
        }
      }
      if (best >= 0) {
        if (built != best) build(candidates[static_cast<size_t>(best)], roots, cap);
        break;
      }
      if (!preferDdnnf && tryDdnnf(cap, candidates.size())) return;
      if (cap >= maxNodes) throw ModelError(failure);
    }
  }
  bdd_->setMaxNodes(maxNodes);  // the race's budget does not bind later evidence sets
  stats_.compileSeconds = secondsSince(t0) - stats_.orderSeconds;
  prepared_ = true;
}

void ExactBackend::build(const std::vector<int>& order, const std::vector<Literal>& roots, size_t maxNodes) {
  cache_.clear();
  stats_.compiledNodes = 0;
  const size_t nf = program_.facts.size();
  bdd_ = std::make_unique<Bdd>(static_cast<uint32_t>(nf), maxNodes);
  factLevel_.assign(nf, 0);
  for (size_t i = 0; i < order.size(); ++i) factLevel_[static_cast<size_t>(order[i])] = static_cast<uint32_t>(i);
  pTrue_.assign(nf, 0.0);
  pFalse_.assign(nf, 1.0);
  factBdd_.assign(nf, Bdd::kFalse);
  for (size_t f = 0; f < nf; ++f) {
    if (program_.facts[f].group >= 0) continue;
    factBdd_[f] = bdd_->variable(factLevel_[f]);
    updateWeights(static_cast<int>(f));
  }
  // a group's facts: fact i = not c_1 and ... not c_{i-1} and c_i over its chain
  // variables c_j, whose weights are the conditional probabilities
  for (size_t g = 0; g < program_.groups.size(); ++g) {
    Bdd::Ref prefix = Bdd::kTrue;
    for (int m : program_.groups[g].facts) {
      const Bdd::Ref c = bdd_->variable(factLevel_[static_cast<size_t>(m)]);
      factBdd_[static_cast<size_t>(m)] = bdd_->conj(prefix, c);
      prefix = bdd_->conj(prefix, Bdd::negate(c));
    }
    updateGroupWeights(static_cast<int>(g));
  }
  stats_.variables = nf;
  nodeBdd_.assign(program_.nodes.size(), kUncompiled);
  nodeBdd_[0] = Bdd::kTrue;
  std::vector<int> rootNodes;
  for (Literal l : roots) rootNodes.push_back(logic::nodeOf(l));
  compileNodes(rootNodes);
  baseSize_ = liveSize_ = bdd_->size();
  entryFor(evidenceKey(program_.evidence));
}

void ExactBackend::updateWeights(int fact) {
  const auto& f = program_.facts[static_cast<size_t>(fact)];
  if (f.group >= 0) {
    updateGroupWeights(f.group);
    return;
  }
  const uint32_t level = factLevel_[static_cast<size_t>(fact)];
  pTrue_[level] = f.probability;
  pFalse_[level] = 1.0 - f.probability;
}

void ExactBackend::updateGroupWeights(int group) {
  const auto& members = program_.groups[static_cast<size_t>(group)].facts;
  std::vector<double> p;
  for (int m : members) p.push_back(program_.facts[static_cast<size_t>(m)].probability);
  const auto weights = logic::chainWeights(p);
  for (size_t i = 0; i < members.size(); ++i) {
    const uint32_t level = factLevel_[static_cast<size_t>(members[i])];
    pTrue_[level] = weights[i].pTrue;
    pFalse_[level] = weights[i].pFalse;
  }
}

Bdd::Ref ExactBackend::literalBdd(Literal l) const {
  const Bdd::Ref r = nodeBdd_[static_cast<size_t>(logic::nodeOf(l))];
  return logic::isNegated(l) ? Bdd::negate(r) : r;
}

void ExactBackend::compileNodes(const std::vector<int>& roots) {
  // mark the uncompiled part of the roots' cone, then compile it children first
  std::vector<char> need(program_.nodes.size(), 0);
  int highest = -1;
  for (int r : roots)
    if (nodeBdd_[static_cast<size_t>(r)] == kUncompiled) {
      need[static_cast<size_t>(r)] = 1;
      highest = std::max(highest, r);
    }
  for (int i = highest; i > 0; --i) {
    if (!need[static_cast<size_t>(i)]) continue;
    for (Literal c : program_.nodes[static_cast<size_t>(i)].children) {
      const auto ci = static_cast<size_t>(logic::nodeOf(c));
      if (nodeBdd_[ci] == kUncompiled) need[ci] = 1;
    }
  }
  for (int i = 1; i <= highest; ++i) {
    if (!need[static_cast<size_t>(i)]) continue;
    const GroundNode& n = program_.nodes[static_cast<size_t>(i)];
    Bdd::Ref r = Bdd::kTrue;
    switch (n.kind) {
      case GroundNode::Kind::True:
        r = Bdd::kTrue;
        break;
      case GroundNode::Kind::Fact:
        r = factBdd_[static_cast<size_t>(n.fact)];
        break;
      case GroundNode::Kind::And:
      case GroundNode::Kind::Or: {
        std::vector<Bdd::Ref> kids;
        kids.reserve(n.children.size());
        for (Literal c : n.children) kids.push_back(literalBdd(c));
        r = n.kind == GroundNode::Kind::And ? bdd_->conjAll(std::move(kids)) : bdd_->disjAll(std::move(kids));
        break;
      }
    }
    nodeBdd_[static_cast<size_t>(i)] = r;
    ++stats_.compiledNodes;
  }
  stats_.bddNodes = bdd_->size();
}

ExactBackend::EvidenceEntry& ExactBackend::entryFor(const std::vector<Literal>& key) {
  auto it = cache_.find(key);
  if (it != cache_.end()) return it->second;
  const size_t budget = std::max(static_cast<size_t>(params_.getInt("cache_nodes")), 2 * baseSize_);
  const bool keep = cache_.size() < kMaxCachedEvidenceSets && bdd_->size() <= budget;
  if (!keep && bdd_->size() > 2 * std::max(budget, liveSize_)) {
    // drop what the sets computed without being kept left behind; the
    // program's circuits and the cached sets stay
    std::vector<Bdd::Ref*> roots;
    for (auto& r : nodeBdd_)
      if (r != kUncompiled) roots.push_back(&r);
    for (auto& r : factBdd_) roots.push_back(&r);
    for (auto& [k, cached] : cache_) {
      roots.push_back(&cached.evidence);
      for (auto& c : cached.conditioned) roots.push_back(&c);
    }
    bdd_->compact(roots);
    for (auto& [k, cached] : cache_) {
      std::vector<Bdd::Ref> sweepRoots{cached.evidence};
      sweepRoots.insert(sweepRoots.end(), cached.conditioned.begin(), cached.conditioned.end());
      cached.sweep = bdd_->sweepOf(sweepRoots);
    }
    liveSize_ = bdd_->size();
  }
  std::vector<int> nodes;
  for (Literal l : key) nodes.push_back(logic::nodeOf(l));
  compileNodes(nodes);
  EvidenceEntry entry;
  std::vector<Bdd::Ref> lits;
  lits.reserve(key.size());
  for (Literal l : key) lits.push_back(literalBdd(l));
  // deepest top variable first, folded one by one: on chains each step adds O(1) nodes
  std::sort(lits.begin(), lits.end(),
            [&](Bdd::Ref a, Bdd::Ref b) { return bdd_->level(a) > bdd_->level(b); });
  Bdd::Ref e = Bdd::kTrue;
  for (Bdd::Ref l : lits) {
    e = bdd_->conj(e, l);
    if (e == Bdd::kFalse) break;
  }
  entry.evidence = e;
  std::vector<Bdd::Ref> roots{e};
  for (const auto& q : program_.queries) {
    const Bdd::Ref qe = e == Bdd::kFalse ? Bdd::kFalse : bdd_->conj(literalBdd(q.literal), e);
    entry.conditioned.push_back(qe);
    roots.push_back(qe);
  }
  entry.sweep = bdd_->sweepOf(roots);
  stats_.bddNodes = bdd_->size();
  if (!keep) {
    uncached_ = std::move(entry);
    return uncached_;
  }
  return cache_.emplace(key, std::move(entry)).first->second;
}

std::string ExactBackend::literalName(Literal l) const {
  const auto& n = program_.nodes[static_cast<size_t>(logic::nodeOf(l))];
  std::string name = n.name.empty() ? "node " + std::to_string(logic::nodeOf(l)) : n.name;
  return name + (logic::isNegated(l) ? "=false" : "=true");
}

std::vector<Literal> ExactBackend::usedEvidence(const std::vector<EvidenceItem>& evidence,
                                                bool useProgramEvidence) const {
  if (!prepared_) throw Error("exact inference: called before prepare()");
  const std::vector<EvidenceItem>& used =
      (evidence.empty() && useProgramEvidence) ? program_.evidence : evidence;
  for (const EvidenceItem& e : used)
    if (e.literal == 0 || static_cast<size_t>(logic::nodeOf(e.literal)) >= program_.nodes.size())
      throw ModelError("exact inference: evidence literal " + std::to_string(e.literal) +
                       " is not a node of the prepared program");
  return evidenceKey(used);
}

ImpossibleEvidence ExactBackend::impossibleEvidence(const std::vector<Literal>& key) const {
  std::ostringstream os;
  os << "exact inference: the evidence has probability 0 (";
  for (size_t i = 0; i < key.size(); ++i) os << (i ? ", " : "") << literalName(key[i]);
  os << ")";
  return ImpossibleEvidence(os.str());
}

InferenceResult ExactBackend::marginals(const std::vector<EvidenceItem>& evidence, bool useProgramEvidence) {
  const std::vector<Literal> key = usedEvidence(evidence, useProgramEvidence);
  if (ddnnf_) return marginalsDdnnf(key);
  EvidenceEntry& entry = entryFor(key);
  bdd_->evaluate(entry.sweep, pTrue_, pFalse_, pos_, neg_);
  stats_.circuitNodes = entry.sweep.size();
  const Scaled pe = Bdd::valueOf(entry.evidence, pos_, neg_);
  if (pe.isZero()) throw impossibleEvidence(key);
  InferenceResult result;
  result.evidenceProbability = pe.value();
  result.logEvidenceProbability = pe.logValue();
  result.marginals.reserve(program_.queries.size());
  for (size_t q = 0; q < program_.queries.size(); ++q) {
    const Scaled pq = Bdd::valueOf(entry.conditioned[q], pos_, neg_);
    const double p = std::clamp(ratio(pq, pe), 0.0, 1.0);
    result.marginals.push_back(Marginal{program_.queries[q].name, p, 0.0});
  }
  return result;
}

std::vector<std::pair<std::string, std::string>> ExactBackend::statistics() const {
  std::vector<std::pair<std::string, std::string>> out;
  auto add = [&](const char* key, auto value) {
    std::ostringstream os;
    os << value;
    out.emplace_back(key, os.str());
  };
  add("compiler", stats_.compiler);
  add("variables", stats_.variables);
  add("compile_seconds", stats_.compileSeconds);
  add("circuit_nodes", stats_.circuitNodes);
  if (ddnnf_) {
    add("circuit_edges", stats_.circuitEdges);
    add("decisions", stats_.search.decisions);
    add("conflicts", stats_.search.conflicts);
    add("cache_hits", stats_.search.cacheHits);
  } else {
    add("bdd_nodes", stats_.bddNodes);
  }
  return out;
}

void ExactBackend::setProbabilities(const std::vector<logic::ProbabilityUpdate>& updates) {
  if (!prepared_) throw Error("exact inference: setProbabilities() called before prepare()");
  for (const auto& u : updates) {
    if (u.fact < 0 || static_cast<size_t>(u.fact) >= program_.facts.size())
      throw ModelError("exact inference: no fact " + std::to_string(u.fact) + " (the program has " +
                       std::to_string(program_.facts.size()) + ")");
    if (!(u.probability >= 0.0 && u.probability <= 1.0))
      throw ModelError("exact inference: probability " + std::to_string(u.probability) + " for fact '" +
                       program_.facts[static_cast<size_t>(u.fact)].name + "' is outside [0, 1]");
  }
  // check the groups' sums on the updated values before changing anything
  std::vector<int> touchedGroups;
  {
    std::map<int, double> changed;
    for (const auto& u : updates) changed[u.fact] = u.probability;
    for (const auto& [f, p] : changed) {
      const int g = program_.facts[static_cast<size_t>(f)].group;
      if (g >= 0) touchedGroups.push_back(g);
    }
    std::sort(touchedGroups.begin(), touchedGroups.end());
    touchedGroups.erase(std::unique(touchedGroups.begin(), touchedGroups.end()), touchedGroups.end());
    for (int g : touchedGroups) {
      double sum = 0;
      for (int m : program_.groups[static_cast<size_t>(g)].facts) {
        auto c = changed.find(m);
        sum += c != changed.end() ? c->second : program_.facts[static_cast<size_t>(m)].probability;
      }
      if (sum > 1.0 + 1e-9) {
        std::ostringstream os;
        os << "exact inference: new probabilities of annotated disjunction '"
           << program_.groups[static_cast<size_t>(g)].name << "' sum to " << sum << ", above 1";
        throw ModelError(os.str());
      }
    }
  }
  for (const auto& u : updates) {
    program_.facts[static_cast<size_t>(u.fact)].probability = u.probability;
    if (!ddnnf_ && program_.facts[static_cast<size_t>(u.fact)].group < 0) updateWeights(u.fact);
  }
  if (ddnnf_) {
    setDdnnfWeights();
    return;
  }
  for (int g : touchedGroups) updateGroupWeights(g);
}

}  // namespace semap::inference
