// Most probable explanation on the compiled OBDD: the most probable world in
// which the evidence holds, by max-product over the evidence's BDD (the
// semiring of ProbLog2's `mpe --use-semiring`, on our circuit), in log space.
//
// Two things make it more than "replace + by max in evaluate()":
//
// * Variables a path skips are free: each takes its more probable value, so
//   an edge that jumps levels multiplies by the best weight of every level it
//   jumps (kept as prefix sums, one term per unit below).
//
// * An annotated disjunction is a chain of variables c_1..c_k (member i =
//   ¬c_1 ∧ … ∧ ¬c_(i−1) ∧ c_i), and once some c_i is true the later c_j no
//   longer change the world: their two values are the same world and must
//   not be weighed (a sum, 1, not a max). So inside a group's block of levels
//   (variable_order.hpp keeps a group's facts adjacent and in order) the
//   search carries one bit, "open" (no member chosen yet) or "closed", and
//   every value below is a pair, one per state. A unit is a group's block or
//   one independent fact; the state is open at the start of every unit.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "exact_backend.hpp"

namespace semap::inference {

using logic::Literal;

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

/// Best log weights per state (open, closed) at some level.
struct StatePair {
  double open = kNegInf;
  double closed = kNegInf;
};

double best(const StatePair& p) { return std::max(p.open, p.closed); }

/// The levels' units and weights, and the weight of leaving levels free.
class Levels {
 public:
  Levels(const logic::GroundProgram& program, const std::vector<uint32_t>& factLevel, const std::vector<double>& pTrue,
         const std::vector<double>& pFalse)
      : n_(static_cast<uint32_t>(pTrue.size())), logT_(n_), logF_(n_), unitOf_(n_), unitStart_(n_) {
    for (uint32_t l = 0; l < n_; ++l) {
      logT_[l] = std::log(pTrue[l]);
      logF_[l] = std::log(pFalse[l]);
    }
    // a level is its own unit unless it continues the previous level's group
    std::vector<int> groupAt(n_, -1);
    for (size_t f = 0; f < program.facts.size(); ++f) groupAt[factLevel[f]] = program.facts[f].group;
    for (const auto& g : program.groups)
      for (size_t i = 1; i < g.facts.size(); ++i)
        if (factLevel[static_cast<size_t>(g.facts[i])] != factLevel[static_cast<size_t>(g.facts[i - 1])] + 1)
          throw Error("exact inference: MPE needs each annotated disjunction's facts on adjacent levels in order");
    for (uint32_t l = 0; l < n_; ++l) {
      const bool continues = l > 0 && groupAt[l] >= 0 && groupAt[l] == groupAt[l - 1];
      if (!continues) starts_.push_back(l);
      unitOf_[l] = static_cast<uint32_t>(starts_.size() - 1);
      unitStart_[l] = starts_.back();
    }
    starts_.push_back(n_);
    prefix_.assign(starts_.size(), 0.0);
    for (size_t u = 0; u + 1 < starts_.size(); ++u) prefix_[u + 1] = prefix_[u] + unitBest(static_cast<uint32_t>(u));
  }

  uint32_t size() const { return n_; }
  double logT(uint32_t l) const { return logT_[l]; }
  double logF(uint32_t l) const { return logF_[l]; }
  /// Whether level l starts a unit (the state there is open, whatever came before).
  bool startsUnit(uint32_t l) const { return l >= n_ || unitStart_[l] == l; }
  uint32_t unitOf(uint32_t l) const { return unitOf_[l]; }
  uint32_t unitBegin(uint32_t u) const { return starts_[u]; }
  uint32_t unitEnd(uint32_t u) const { return starts_[u + 1]; }

  /// Best log weight of a unit's outcomes: p or 1 − p for a fact; a member
  /// or none for a group (the chain's weights multiply to those).
  double unitBest(uint32_t u) const {
    double acc = 0, bestOutcome = kNegInf;
    for (uint32_t l = starts_[u]; l < starts_[u + 1]; ++l) {
      bestOutcome = std::max(bestOutcome, acc + logT_[l]);
      acc += logF_[l];
    }
    return std::max(bestOutcome, acc);
  }

  /// Levels [a, b) left free, entered in the states `in`: the best log
  /// weight per state at b.
  StatePair skip(uint32_t a, uint32_t b, StatePair in) const {
    StatePair cur = in;
    uint32_t l = a;
    while (l < b) {
      if (startsUnit(l)) {
        cur = {best(cur), kNegInf};
        const uint32_t last = b >= n_ ? static_cast<uint32_t>(starts_.size() - 1) : unitOf_[b];
        if (unitOf_[l] < last) {  // whole units: their best outcomes
          cur.open += prefix_[last] - prefix_[unitOf_[l]];
          l = starts_[last];
          continue;
        }
      }
      // inside a group's block, up to b
      cur = {cur.open + logF_[l], std::max(cur.closed, cur.open + logT_[l])};
      ++l;
    }
    if (startsUnit(b)) cur = {best(cur), kNegInf};
    return cur;
  }

 private:
  uint32_t n_;
  std::vector<double> logT_, logF_;
  std::vector<uint32_t> unitOf_, unitStart_;
  std::vector<uint32_t> starts_;  ///< first level of each unit, then n
  std::vector<double> prefix_;    ///< sum of the units' best log weights before unit u
};

/// Per internal node and polarity (the node's function, its complement): the
/// best log weight of the levels from the node's down to the terminal that
/// makes that function true, per state entering the node's level.
struct NodeValues {
  std::vector<uint32_t> sweep;  ///< node indices, children first (sorted)
  std::vector<std::array<StatePair, 2>> value;

  StatePair of(Bdd::Ref r) const {
    if ((r >> 1) == 0) return (r & 1u) ? StatePair{} : StatePair{0.0, 0.0};
    const auto it = std::lower_bound(sweep.begin(), sweep.end(), r >> 1);
    return value[static_cast<size_t>(it - sweep.begin())][r & 1u];
  }
};

/// The best of entering a child in states `edge` (what the skipped levels
/// give) and then the child's own value.
double combine(const StatePair& edge, const StatePair& child) {
  return std::max(edge.open + child.open, edge.closed + child.closed);
}

/// What a choice at a tested or skipped level says about its unit's
/// outcome j (0..k−1 a member, k none, for a group; 0 false, 1 true for a
/// fact): an interval [lo, hi].
struct Outcome {
  uint32_t lo = 0, hi = std::numeric_limits<uint32_t>::max();
  void atLeast(uint32_t v) { lo = std::max(lo, v); }
  void atMost(uint32_t v) { hi = std::min(hi, v); }
};

}  // namespace

Explanation ExactBackend::mostProbableExplanation(const std::vector<logic::EvidenceItem>& evidence,
                                                  bool useProgramEvidence) {
  const std::vector<Literal> key = usedEvidence(evidence, useProgramEvidence);
  if (ddnnf_) return explainDdnnf(key);
  const Bdd::Ref root = entryFor(key).evidence;
  const Levels levels(program_, factLevel_, pTrue_, pFalse_);
  const uint32_t n = levels.size();
  auto levelOf = [&](Bdd::Ref r) { return (r >> 1) == 0 ? n : bdd_->node(r >> 1).level; };

  // the two branches of node `idx` entered in state `s` (0 open, 1 closed):
  // their log weight and the state after the node's level
  auto branch = [&](uint32_t level, int s, bool hi, double& weight) {
    const bool mid = !levels.startsUnit(level);
    // a member was chosen: this variable does not change the world. (A
    // reduced BDD of a function of the world never tests it there, since the
    // function cannot depend on it; kept so that the search is right anyway.)
    if (mid && s == 1) {
      weight = 0;
      return 1;
    }
    weight = hi ? levels.logT(level) : levels.logF(level);
    return hi ? 1 : 0;  // choosing a member closes the unit (for a fact the next level starts a unit anyway)
  };
  auto edge = [&](uint32_t level, int after, Bdd::Ref child) {
    StatePair in;
    (after == 0 ? in.open : in.closed) = 0.0;
    return levels.skip(level + 1, levelOf(child), in);
  };

  NodeValues nv;
  // the better branch of a node (polarity c) entered in state s, by the
  // children's values in nv: its value, whether it is hi, the state after it
  struct Choice {
    double value = kNegInf;
    bool hi = true;
    int after = 0;
  };
  auto choose = [&](const Bdd::NodeView& nd, uint32_t c, int s) {
    Choice best;
    for (bool hi : {true, false}) {
      double w = 0;
      const int after = branch(nd.level, s, hi, w);
      const Bdd::Ref child = (hi ? nd.hi : nd.lo) ^ c;
      const double v = w + combine(edge(nd.level, after, child), nv.of(child));
      if (v > best.value) best = Choice{v, hi, after};
    }
    return best;
  };
  nv.sweep = bdd_->sweepOf({root});
  nv.value.resize(nv.sweep.size());
  for (size_t i = 0; i < nv.sweep.size(); ++i) {
    const Bdd::NodeView nd = bdd_->node(nv.sweep[i]);
    for (uint32_t c = 0; c < 2; ++c) {
      nv.value[i][c] = StatePair{choose(nd, c, 0).value, choose(nd, c, 1).value};
    }
  }
  const StatePair top = levels.skip(0, levelOf(root), StatePair{0.0, kNegInf});
  const double total = combine(top, nv.of(root));
  if (!(total > kNegInf)) throw impossibleEvidence(key);

  // walk down the best path, noting what each tested level and each state
  // on arriving at a level says about its unit's outcome
  std::vector<Outcome> outcome(n == 0 ? 0 : levels.unitOf(n - 1) + 1);
  auto note = [&](uint32_t level, int state) {  // the state entering `level`
    if (level >= n || levels.startsUnit(level)) return;
    const uint32_t i = level - levels.unitBegin(levels.unitOf(level));
    Outcome& o = outcome[levels.unitOf(level)];
    if (state == 1)
      o.atMost(i - 1);  // a member before this one
    else
      o.atLeast(i);
  };
  auto arriveState = [&](const StatePair& e, const StatePair& child) {
    return e.open + child.open >= e.closed + child.closed ? 0 : 1;
  };
  Bdd::Ref at = root;
  int state = arriveState(top, nv.of(root));
  while ((at >> 1) != 0) {
    const Bdd::NodeView nd = bdd_->node(at >> 1);
    const uint32_t c = at & 1u;
    note(nd.level, state);
    const Choice best = choose(nd, c, state);
    const bool mid = !levels.startsUnit(nd.level);
    if (!(mid && state == 1)) {  // the variable's value decides the unit here
      const uint32_t i = nd.level - levels.unitBegin(levels.unitOf(nd.level));
      Outcome& o = outcome[levels.unitOf(nd.level)];
      if (best.hi) {  // member i (a fact: true)
        o.atLeast(i);
        o.atMost(i);
      } else {  // a later member or none (a fact: false)
        o.atLeast(i + 1);
      }
    }
    const Bdd::Ref child = (best.hi ? nd.hi : nd.lo) ^ c;
    state = arriveState(edge(nd.level, best.after, child), nv.of(child));
    at = child;
  }

  // each unit's best outcome within what the path allows
  std::vector<int> factAt(n, -1);
  for (size_t f = 0; f < factLevel_.size(); ++f) factAt[factLevel_[f]] = static_cast<int>(f);
  Explanation out;
  out.facts.assign(program_.facts.size(), 0);
  out.logProbability = 0;
  for (uint32_t u = 0; u < outcome.size(); ++u) {
    const uint32_t b = levels.unitBegin(u), e = levels.unitEnd(u);
    const uint32_t k = e - b;  // outcome k: no member (for a fact: "false" is outcome 1)
    double acc = 0, bestW = kNegInf;
    uint32_t bestJ = k;
    for (uint32_t j = 0; j <= k; ++j) {
      const double w = j < k ? acc + levels.logT(b + j) : acc;
      if (j >= outcome[u].lo && j <= outcome[u].hi && w > bestW) {
        bestW = w;
        bestJ = j;
      }
      if (j < k) acc += levels.logF(b + j);
    }
    if (!(bestW > kNegInf)) throw Error("exact inference: MPE found no outcome of a unit on its best path");
    if (bestJ < k) out.facts[static_cast<size_t>(factAt[b + bestJ])] = 1;
    out.logProbability += bestW;
  }
  // the world must satisfy the evidence: cheap, and it guards the search above
  const std::vector<char> values = logic::nodeValues(program_, out.facts);
  for (Literal l : key)
    if (!logic::literalHolds(values, l))
      throw Error("exact inference: MPE built a world that violates the evidence (" + literalName(l) + ")");
  return out;
}

}  // namespace semap::inference
