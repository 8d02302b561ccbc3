// The solution-collecting builtins: findall/3,4, all/3 and all_or_none/3 over
// probabilistic solutions, the aggregates, clause/2,3 and select_weighted/5.

#include <algorithm>
#include <map>

#include "grounder.hpp"

namespace semap::logic {

int Grounder::findall(uint32_t templ, uint32_t goal, uint32_t result, int32_t next, bool allowEmpty,
                      const char* who) {
  {
    uint32_t r = deref(result);
    std::vector<uint32_t> items;
    uint32_t tail = kNone;
    if (heap_[r].tag != REF && !listItems(r, items, &tail) && !isVar(tail))
      fail("CallModeError", std::string(who) + ": the result '" + show(r) + "' is neither a variable nor a list");
  }
  const auto depth = static_cast<uint32_t>(stack_.size());
  const uint32_t savedFloor = consumeFloor_;
  consumeFloor_ = kNone;
  struct Solution {
    TermId instance;
    std::vector<Lit> lits;
  };
  std::vector<Solution> sols;
  const TermId asCalled = toTerm(goal);  // for the message below, before the goal's variables are bound
  collect(goal, [&](size_t from) {
    // an endless generator (between(1, inf, X)) under findall: the same bound
    // as on derived atoms, not memory until the machine runs out
    if (sols.size() >= options_.maxAnswers)
      fail("GroundingError", std::string(who) + " collected more than " + std::to_string(options_.maxAnswers) +
                                 " solutions of '" + st_.str(asCalled) +
                                 "': the goal may have infinitely many (raise --max-answers if not)");
    sols.push_back(Solution{toTerm(templ), std::vector<Lit>(lits_.begin() + static_cast<long>(from), lits_.end())});
  });
  const bool cyclic = consumeFloor_ != kNone && consumeFloor_ < depth;
  consumeFloor_ = std::min(savedFloor, consumeFloor_);
  if (cyclic)
    fail("IndirectCallCycleError", std::string(who) + " over '" + show(goal) + "' calls itself (a cycle through " + who + ")");
  std::vector<size_t> choices;
  for (size_t i = 0; i < sols.size(); ++i) {
    normalize(sols[i].lits);
    if (!sols[i].lits.empty()) choices.push_back(i);
  }
  if (choices.size() > options_.maxFindallChoices)
    fail("GroundingError", std::string(who) + " over " + std::to_string(choices.size()) +
                               " probabilistic solutions would create 2^" + std::to_string(choices.size()) +
                               " lists");
  const uint64_t combos = uint64_t(1) << choices.size();
  for (uint64_t n = combos; n-- > 0;) {
    std::vector<bool> chosen(sols.size(), true);
    for (size_t b = 0; b < choices.size(); ++b) chosen[choices[b]] = (n >> b) & 1;
    std::vector<Lit> lits;
    bool any = false;
    for (size_t i = 0; i < sols.size(); ++i) {
      if (chosen[i]) {
        any = true;
        lits.insert(lits.end(), sols[i].lits.begin(), sols[i].lits.end());
      } else {
        lits.push_back(-disjunction({sols[i].lits}));
      }
    }
    if (!any && !allowEmpty) continue;
    if (!normalize(lits)) continue;
    if (std::find(lits.begin(), lits.end(), -1) != lits.end()) continue;
    lits.erase(std::remove(lits.begin(), lits.end(), 1), lits.end());
    const Mark m = mark();
    std::vector<uint32_t> items;
    for (size_t i = 0; i < sols.size(); ++i) {
      if (!chosen[i]) continue;
      VarMap vm(st_.varCount(sols[i].instance), kNone);
      items.push_back(build(sols[i].instance, vm));
    }
    uint32_t list = makeList(items);
    if (unify(result, list)) {
      const size_t base = lits_.size();
      lits_.insert(lits_.end(), lits.begin(), lits.end());
      int r = solve(next);
      lits_.resize(base);
      undo(m);
      if (r != -1) return r;
    } else {
      undo(m);
    }
  }
  return -1;
}

// '$aggregate'(Op, Value, Group, Body, Result): one answer per group of the
// body's solutions, with the aggregate of their values (library(aggregate)).
int Grounder::aggregate(const Goal& g) {
  const uint32_t h = deref(g.term);
  const TermId op = groundTerm(argOf(h, 0));
  const uint32_t value = argOf(h, 1), group = argOf(h, 2), body = argOf(h, 3), result = argOf(h, 4);
  uint32_t pair = newStruct(st_.sMinus, {group, value});
  uint32_t list = newVar();
  const std::string opName = op == kNone ? "" : st_.symbolName(st_.name(op));
  auto cb = static_cast<uint32_t>(callbacks_.size());
  int outcome = -1;
  callbacks_.push_back([&, h, g]() -> int {
    std::vector<uint32_t> items;
    listItems(list, items);
    // group the pairs, keeping first-appearance order
    std::vector<TermId> keys;
    std::map<TermId, std::vector<TermId>> values;
    for (uint32_t it : items) {
      TermId p = groundTerm(it);
      if (p == kNone) fail("InstantiationError", "an aggregate over non-ground values");
      TermId k = st_.arg(p, 0), v = st_.arg(p, 1);
      if (!values.count(k)) keys.push_back(k);
      values[k].push_back(v);
    }
    for (TermId k : keys) {
      const auto& vs = values[k];
      TermId res;
      if (opName == "count") {
        res = st_.integer(static_cast<int64_t>(vs.size()));
      } else if (opName == "list") {
        res = st_.list(vs);
      } else if (opName == "set") {
        std::vector<TermId> s = vs;
        std::sort(s.begin(), s.end(), [&](TermId a, TermId b) { return st_.compare(a, b) < 0; });
        s.erase(std::unique(s.begin(), s.end()), s.end());
        res = st_.list(s);
      } else if (opName == "sum" || opName == "avg") {
        Num acc{true, 0, 0};
        for (TermId v : vs) {
          Num x = evalT(v, nullptr);
          acc = evalCompound(st_.sPlus, 2, std::vector<Num>{acc, x}.data());
        }
        if (opName == "avg") acc = Num{false, 0, acc.value() / static_cast<double>(vs.size())};
        res = acc.isInt ? st_.integer(acc.i) : st_.floating(acc.f);
      } else if (opName == "max" || opName == "min") {
        TermId best = vs[0];
        for (TermId v : vs) {
          double a = evalT(v, nullptr).value(), b = evalT(best, nullptr).value();
          if (opName == "max" ? a > b : a < b) best = v;
        }
        res = best;
      } else {
        fail("GroundingError", "unknown aggregate '" + opName + "' (use count, sum, avg, min, max, list, set)");
      }
      const Mark m = mark();
      bool ok = unifyGT(group, k) && unifyGT(result, res);
      int r = ok ? solve(g.next) : -1;
      undo(m);
      if (r != -1) {
        outcome = r;
        return r;
      }
    }
    (void)h;
    return -1;
  });
  const size_t gm = goals_.size();
  int32_t k = pushGoal(kCallback, cb, -1);
  int r = findall(pair, body, list, k, false, "aggregate");
  goals_.resize(gm);
  callbacks_.pop_back();
  return outcome != -1 ? outcome : r;
}

int Grounder::clauseBuiltin(uint32_t head, uint32_t body, uint32_t prob, int32_t next) {
  SymbolId name;
  uint32_t arity;
  uint32_t hd = deref(head);
  std::vector<uint32_t> list;
  if (heap_[hd].tag == REF) {
    // every user clause, in program order
    for (uint32_t ci = 0; ci < db_.clauses.size(); ++ci)
      if (!db_.clauses[ci].library && !db_.clauses[ci].negative) list.push_back(ci);
  } else {
    if (!isCallable(hd, name, arity)) fail("TypeError", "clause/2: the head is not callable");
    const Predicate* p = findPredicate(name, arity);
    if (!p) return -1;
    list = p->clauses;
  }
  for (uint32_t ci : list) {
    const Clause& c = db_.clauses[ci];
    const Mark m = mark();
    VarMap vm(c.nvars, kNone);
    bool ok = unifyT(hd, c.head, vm);
    if (ok) {
      TermId b = c.body;
      ok = unifyT(body, b, vm);
    }
    if (ok && prob != kNone) {
      double pv = 1.0;
      if (c.ad >= 0) pv = evalT(db_.ads[static_cast<size_t>(c.ad)].probabilities[static_cast<size_t>(c.headIndex)], &vm).value();
      ok = unifyGT(prob, st_.floating(pv));
    }
    int r = ok ? solve(next) : -1;
    undo(m);
    if (r != -1) return r;
  }
  return -1;
}

int Grounder::selectWeighted(uint32_t id, uint32_t weights, uint32_t values, uint32_t value, uint32_t rest,
                             int32_t next) {
  std::vector<uint32_t> ws, vs;
  if (!listItems(weights, ws) || !listItems(values, vs) || ws.size() != vs.size())
    fail("TypeError", "select_weighted/5: weights and values must be lists of equal length");
  TermId idT = groundTerm(id), wT = groundTerm(weights), vT = groundTerm(values);
  if (idT == kNone || wT == kNone || vT == kNone)
    fail("InstantiationError", "select_weighted/5: the identifier, weights and values must be ground");
  double total = 0;
  std::vector<double> w;
  for (uint32_t x : ws) {
    w.push_back(eval(x).value());
    total += w.back();
  }
  if (total <= 0) return -1;
  TermId key = st_.compound(sChoice_, {st_.atom("select_weighted"), idT, wT, vT});
  auto it = choiceIndex_.find(key);
  if (it == choiceIndex_.end()) {
    int group = static_cast<int>(groups_.size());
    groups_.push_back(GroupInfo{"select_weighted(" + st_.str(idT) + ")"});
    std::vector<uint32_t> nodes;
    for (size_t i = 0; i < w.size(); ++i) {
      TermId name = st_.compound(st_.symbol("select_weighted"), {idT, st_.integer(static_cast<int64_t>(i))});
      nodes.push_back(newFactNode(name, w[i] / total, group));
    }
    it = choiceIndex_.emplace(key, std::move(nodes)).first;
  }
  const std::vector<uint32_t> nodes = it->second;
  for (size_t i = 0; i < vs.size(); ++i) {
    if (w[i] <= 0) continue;
    const Mark m = mark();
    std::vector<uint32_t> others;
    for (size_t j = 0; j < vs.size(); ++j)
      if (j != i) others.push_back(vs[j]);
    bool ok = unify(value, vs[i]) && unify(rest, makeList(others));
    int r = ok ? proceedLit(static_cast<Lit>(nodes[i] + 1), next) : -1;
    undo(m);
    if (r != -1) return r;
  }
  return -1;
}


}  // namespace semap::logic
