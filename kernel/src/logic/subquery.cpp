// subquery/2,3,5: the probability of a goal computed while grounding (the
// result enters the program as a deterministic value). Small subprograms are
// evaluated by enumerating their possible worlds; larger ones by the "exact"
// inference plugin.

#include <cmath>

#include "grounder.hpp"
#include "semap/plugin/loader.hpp"

namespace semap::logic {

namespace {

// P(query_i | evidence) by enumerating every world of the facts (groups:
// exactly one of their facts or none). Only for a few facts.
std::vector<double> enumerateWorlds(const GroundProgram& gp) {
  const size_t nf = gp.facts.size();
  std::vector<int> independent;
  std::vector<std::vector<int>> groups(gp.groups.size());
  for (size_t f = 0; f < nf; ++f) {
    if (gp.facts[f].group < 0) independent.push_back(static_cast<int>(f));
    else groups[static_cast<size_t>(gp.facts[f].group)].push_back(static_cast<int>(f));
  }
  std::vector<size_t> radix;
  for (size_t i = 0; i < independent.size(); ++i) radix.push_back(2);
  for (auto& g : groups) radix.push_back(g.size() + 1);
  std::vector<size_t> digit(radix.size(), 0);
  std::vector<char> value(gp.nodes.size(), 0), factTrue(nf, 0);
  std::vector<double> num(gp.queries.size(), 0);
  double den = 0;
  auto litValue = [&](Literal l) { return literalHolds(value, l); };
  for (;;) {
    double w = 1;
    std::fill(factTrue.begin(), factTrue.end(), 0);
    for (size_t i = 0; i < independent.size(); ++i) {
      int f = independent[i];
      double p = gp.facts[static_cast<size_t>(f)].probability;
      if (digit[i]) {
        factTrue[static_cast<size_t>(f)] = 1;
        w *= p;
      } else {
        w *= 1 - p;
      }
    }
    for (size_t g = 0; g < groups.size(); ++g) {
      size_t d = digit[independent.size() + g];
      if (d == 0) {
        double rest = 1;
        for (int f : groups[g]) rest -= gp.facts[static_cast<size_t>(f)].probability;
        w *= std::max(0.0, rest);
      } else {
        int f = groups[g][d - 1];
        factTrue[static_cast<size_t>(f)] = 1;
        w *= gp.facts[static_cast<size_t>(f)].probability;
      }
    }
    if (w > 0) {
      value = nodeValues(gp, factTrue);
      bool ok = true;
      for (const auto& e : gp.evidence) ok = ok && litValue(e.literal) == e.value;
      if (ok) {
        den += w;
        for (size_t q = 0; q < gp.queries.size(); ++q)
          if (litValue(gp.queries[q].literal)) num[q] += w;
      }
    }
    size_t k = 0;
    while (k < digit.size() && ++digit[k] == radix[k]) digit[k++] = 0;
    if (k == digit.size()) break;
  }
  if (den <= 0) throw ModelError("subquery: the evidence has probability 0");
  for (double& x : num) x /= den;
  return num;
}

}  // namespace

int Grounder::subquery(const Goal& g, uint32_t arity) {
  const uint32_t h = deref(g.term);
  const uint32_t goal = argOf(h, 0);
  const uint32_t result = argOf(h, 1);
  std::vector<EvidenceEntry> evidence;
  if (arity >= 3) {
    std::vector<uint32_t> items;
    if (!listItems(argOf(h, 2), items)) fail("InstantiationError", "subquery/3: the evidence must be a list");
    for (uint32_t e : items) {
      bool value = true;
      uint32_t t = deref(e);
      SymbolId n;
      uint32_t k;
      while (isCallable(t, n, k) && k == 1 && (n == st_.sNot || n == st_.sNot2)) {
        value = !value;
        t = deref(argOf(t, 0));
      }
      std::vector<std::vector<Lit>> sols;
      bool det = false;
      collect(t, [&](size_t from) {
        if (lits_.size() == from) det = true;
        else sols.emplace_back(lits_.begin() + static_cast<long>(from), lits_.end());
      });
      Lit l = det ? 1 : sols.empty() ? -1 : disjunction(sols);
      evidence.push_back(EvidenceEntry{show(t), l, value});
    }
  }
  std::vector<std::vector<Lit>> sols;
  bool det = false;
  collect(goal, [&](size_t from) {
    if (lits_.size() == from) det = true;
    else sols.emplace_back(lits_.begin() + static_cast<long>(from), lits_.end());
  });
  Lit l = det ? 1 : sols.empty() ? -1 : disjunction(sols);
  GroundProgram sub = emit({QueryItem{show(goal), l}}, evidence);
  double p;
  if (sub.facts.size() <= 20) {
    p = enumerateWorlds(sub)[0];
  } else {
    auto backend = loadInferenceBackend("exact");
    backend->prepare(sub);
    p = backend->marginals({}, true).marginals.at(0).probability;
  }
  const Mark m = mark();
  return proceed(unifyGT(result, st_.floating(p)), g.next, m);
}

}  // namespace semap::logic
