// The grounding machine's goal solver (conjunctions, cut, if-then-else,
// negation as failure) and its entry point, which grounds every query and
// evidence literal. Its term heap and unification are in grounder_terms.cpp,
// its predicates and SCC-wise tabling (each tabled call pattern is evaluated
// once; mutually recursive tables are re-run by their leader until no new
// answer appears) in grounder_tables.cpp.

#include "grounder.hpp"

#include <algorithm>

namespace semap::logic {

// Variables of stored terms (see Grounder::tooManyVariables) allowed for each
// kAnswersPerVariable answers of GroundingOptions::maxAnswers (the programs of
// ProbLog2's corpus and benchmarks store at most about 100 in all).
constexpr uint64_t kAnswersPerVariable = 2;

Grounder::Grounder(TermStore& store, Database& db, const GroundingOptions& options)
    : st_(store), db_(db), options_(options) {
  sCallN_ = st_.symbol("call");
  sFindall_ = st_.symbol("findall");
  sForall_ = st_.symbol("forall");
  sOnce_ = st_.symbol("once");
  sIs_ = st_.symbol("is");
  sBetween_ = st_.symbol("between");
  sAll_ = st_.symbol("all");
  sAllOrNone_ = st_.symbol("all_or_none");
  sAggregate_ = st_.symbol("$aggregate");
  sChoice_ = st_.symbol("$choice");
  sAgg_ = st_.symbol("$agg");
  sGroup_ = st_.symbol("$group");
  sIfThen_ = st_.symbol("->");
  heap_.reserve(1 << 16);
  varBudget_ = static_cast<uint64_t>(options_.maxAnswers) / kAnswersPerVariable;
  initBuiltins();
}

// ---- solving ------------------------------------------------------------

int32_t Grounder::pushGoal(uint32_t term, uint32_t barrier, int32_t next) {
  goals_.push_back(Goal{term, barrier, next});
  return static_cast<int32_t>(goals_.size() - 1);
}

int Grounder::proceedLit(Lit l, int32_t next) {
  if (l == 0 || l == 1) return solve(next);
  if (l == -1) return -1;
  lits_.push_back(l);
  int r = solve(next);
  lits_.pop_back();
  return r;
}

int Grounder::proceed(bool ok, int32_t next, const Mark& m) {
  int r = ok ? solve(next) : -1;
  undo(m);
  return r;
}

void Grounder::collect(uint32_t goal, const std::function<void(size_t from)>& onSolution) {
  const size_t from = lits_.size();
  const auto cb = static_cast<uint32_t>(callbacks_.size());
  callbacks_.push_back([&onSolution, from]() {
    onSolution(from);
    return -1;
  });
  const size_t gm = goals_.size();
  int32_t k = pushGoal(kCallback, cb, -1);
  const uint32_t barrier = newBarrier();
  int32_t g = pushGoal(goal, barrier, k);
  const Mark m = mark();
  const BarrierScope scope(*this, barrier);
  solve(g);
  undo(m);
  goals_.resize(gm);
  callbacks_.pop_back();
}

int Grounder::solve(int32_t gi) {
  const Goal g = goals_[gi];
  if (g.term == kCallback) return callbacks_[g.barrier]();
  const uint32_t h = deref(g.term);
  SymbolId name;
  uint32_t arity;
  if (heap_[h].tag == REF) fail("InstantiationError", "a goal is an unbound variable");
  if (!isCallable(h, name, arity)) fail("TypeError", "the goal '" + show(h) + "' is not callable");

  if (arity == 2 && name == st_.sComma) {
    const size_t gm = goals_.size();
    int32_t b = pushGoal(argOf(h, 1), g.barrier, g.next);
    int32_t a = pushGoal(argOf(h, 0), g.barrier, b);
    int r = solve(a);
    goals_.resize(gm);
    return r;
  }
  if (arity == 0) {
    if (name == st_.sTrue) return solve(g.next);
    if (name == st_.sFail || name == st_.sFalse) return -1;
    if (name == st_.sCut) {
      if (!contexts_.empty()) contexts_.back().called(h);
      checkCut(g.barrier);
      int r = solve(g.next);
      if (r != -1) return r;
      return static_cast<int>(g.barrier);
    }
  }
  if (arity == 2 && name == st_.sSemicolon) {
    uint32_t left = deref(argOf(h, 0));
    SymbolId ln;
    uint32_t la;
    if (isCallable(left, ln, la) && la == 2 && (ln == sIfThen_ || ln == st_.sSoftArrow)) {
      return ifThenElse(argOf(left, 0), argOf(left, 1), argOf(h, 1), g.barrier, g.next);
    }
    const size_t gm = goals_.size();
    int r = solve(pushGoal(left, g.barrier, g.next));
    goals_.resize(gm);
    if (r != -1) return r;
    r = solve(pushGoal(argOf(h, 1), g.barrier, g.next));
    goals_.resize(gm);
    return r;
  }
  if (arity == 2 && (name == sIfThen_ || name == st_.sSoftArrow)) {
    return ifThenElse(argOf(h, 0), argOf(h, 1), newGT(st_.atom(st_.sFail)), g.barrier, g.next);
  }
  if (arity == 1 && (name == st_.sNot || name == st_.sNot2)) return negation(argOf(h, 0), g.next);
  if (name == sOnce_ && arity == 1)  // once(G) is (G -> true ; fail)
    return ifThenElse(argOf(h, 0), newGT(st_.trueAtom()), newGT(st_.atom(st_.sFail)), g.barrier, g.next);
  if (name == sCallN_ && arity >= 1) {
    if (!contexts_.empty()) contexts_.back().called(h);
    uint32_t goal = deref(argOf(h, 0));
    if (arity > 1) {
      SymbolId gn;
      uint32_t ga;
      if (heap_[goal].tag == REF) fail("InstantiationError", "call/" + std::to_string(arity) + " of an unbound goal");
      if (!isCallable(goal, gn, ga)) fail("TypeError", "call/N of the non-callable '" + show(goal) + "'");
      std::vector<uint32_t> args;
      for (uint32_t i = 0; i < ga; ++i) args.push_back(argOf(goal, i));
      for (uint32_t i = 1; i < arity; ++i) args.push_back(argOf(h, i));
      goal = newStruct(gn, args);
    }
    const uint32_t b = newBarrier();
    const size_t gm = goals_.size();
    const BarrierScope scope(*this, b);
    int r = solve(pushGoal(goal, b, g.next));
    goals_.resize(gm);
    return r == static_cast<int>(b) ? -1 : r;
  }
  if (!contexts_.empty()) contexts_.back().called(h);  // where an error of this call is reported
  auto it = builtinIds_.find(predicateKey(name, arity));
  if (it != builtinIds_.end()) return callBuiltin(h, name, arity, g);
  return callUser(h, name, arity, g.next);
}

void Grounder::checkCut(uint32_t barrier) {
  for (auto it = barrierLits_.rbegin(); it != barrierLits_.rend(); ++it) {
    if (it->barrier != barrier) continue;
    if (lits_.size() > it->lits || orderUncertain_ != it->order)
      fail("ProbabilisticCut",
           "a cut (!) after probabilistic goals: the alternatives it removes differ from world to world, "
           "so semap refuses it rather than give a wrong probability; write the clause with \\+ "
           "(or use library(cut))");
    return;
  }
}

// (C -> T ; E) in each possible world: T after the first solution of C, else
// E. When C's first solution is deterministic it is the first in every world:
// commit to it. Otherwise see probabilisticIfThenElse.
int Grounder::ifThenElse(uint32_t cond, uint32_t then, uint32_t otherwise, uint32_t barrier, int32_t next) {
  const uint32_t stop = newBarrier();
  bool found = false, probabilistic = false;
  int result = -1;
  const size_t from = lits_.size();
  const uint64_t order = orderUncertain_;
  const auto cb = static_cast<uint32_t>(callbacks_.size());
  callbacks_.push_back([&, then, barrier, next, from, order]() {
    if (lits_.size() > from || orderUncertain_ != order) {
      probabilistic = true;
      return static_cast<int>(stop);
    }
    found = true;
    const size_t gm = goals_.size();
    result = solve(pushGoal(then, barrier, next));
    goals_.resize(gm);
    return static_cast<int>(stop);  // commit to the first solution of the condition
  });
  const size_t gm = goals_.size();
  int32_t k = pushGoal(kCallback, cb, -1);
  const uint32_t condBarrier = newBarrier();
  int r;
  {
    const BarrierScope scope(*this, condBarrier);
    r = solve(pushGoal(cond, condBarrier, k));
  }
  goals_.resize(gm);
  callbacks_.pop_back();
  if (found) return result;
  if (probabilistic) return probabilisticIfThenElse(cond, then, otherwise, barrier, next);
  if (r != -1 && r != static_cast<int>(stop)) return r;
  r = solve(pushGoal(otherwise, barrier, next));
  goals_.resize(gm);
  return r;
}

// A condition whose first solution is probabilistic. When all its solutions
// are the same instance, its first solution in a world is that instance
// whenever any solution holds: (C, T ; \+ C, E) is exact. When they bind
// variables differently, which one comes first depends on the world (and on
// an order tabling does not keep): refused rather than answered wrongly.
int Grounder::probabilisticIfThenElse(uint32_t cond, uint32_t then, uint32_t otherwise, uint32_t barrier,
                                      int32_t next) {
  const auto depth = static_cast<uint32_t>(stack_.size());
  const uint32_t savedFloor = consumeFloor_;
  consumeFloor_ = kNone;
  std::vector<std::vector<Lit>> solutions;
  bool deterministic = false, same = true;
  TermId instance = kNone;
  collect(cond, [&](size_t from) {
    const TermId t = toTerm(cond);
    if (instance == kNone) instance = t;
    else if (t != instance) same = false;
    if (lits_.size() == from) deterministic = true;
    else if (!deterministic) solutions.emplace_back(lits_.begin() + static_cast<long>(from), lits_.end());
  });
  const bool cyclic = consumeFloor_ != kNone && consumeFloor_ < depth;
  consumeFloor_ = std::min(savedFloor, consumeFloor_);
  if (cyclic)
    fail("NegativeCycle", "the probabilistic condition '" + show(cond) + "' of -> or once/1 depends on itself");
  if (!same)
    fail("ProbabilisticCondition",
         "the condition '" + show(cond) +
             "' of ->, *-> or once/1 is probabilistic and its solutions bind its variables differently: which "
             "one comes first differs from world to world, so semap refuses it rather than give a wrong "
             "probability; write (C, Then ; \\+ C, Else) or use call/1");
  if (instance == kNone) return solve(pushGoal(otherwise, barrier, next));  // cannot happen: C had a solution
  const size_t gm = goals_.size();
  const Lit holds = deterministic ? 1 : disjunction(solutions);
  const Mark m = mark();
  VarMap vm(st_.varCount(instance), kNone);
  int r = -1;
  if (unifyT(cond, instance, vm)) r = proceedLit(holds, pushGoal(then, barrier, next));
  goals_.resize(gm);
  undo(m);
  if (r != -1 || holds == 1) return r;
  r = proceedLit(-holds, pushGoal(otherwise, barrier, next));
  goals_.resize(gm);
  return r;
}

int Grounder::negation(uint32_t goal, int32_t next) {
  const auto depth = static_cast<uint32_t>(stack_.size());
  const uint32_t savedFloor = consumeFloor_;
  consumeFloor_ = kNone;
  std::vector<std::vector<Lit>> solutions;
  bool deterministic = false;
  collect(goal, [&](size_t from) {
    if (lits_.size() == from) deterministic = true;
    else if (!deterministic) solutions.emplace_back(lits_.begin() + static_cast<long>(from), lits_.end());
  });
  const bool cyclic = consumeFloor_ != kNone && consumeFloor_ < depth;
  consumeFloor_ = std::min(savedFloor, consumeFloor_);
  if (cyclic) fail("NegativeCycle", "the negation of '" + show(goal) + "' depends on itself (a negative cycle)");
  if (deterministic) return -1;
  if (solutions.empty()) return solve(next);
  return proceedLit(-disjunction(solutions), next);
}

// ---- queries and evidence ---------------------------------------------------

GroundProgram Grounder::run(GroundingStats& stats) {
  INode t;
  t.kind = INode::True;
  t.isTrue = true;
  nodes_.push_back(t);

  auto termsOf = [&](SymbolId pred, uint32_t arity) {
    std::vector<TermId> out;
    if (!findPredicate(pred, arity)) return out;
    std::vector<uint32_t> args;
    for (uint32_t i = 0; i < arity; ++i) args.push_back(newVar());
    uint32_t goal = newStruct(pred, args);
    std::unordered_set<TermId> seen;
    collect(goal, [&](size_t) {
      TermId x = toTerm(goal);
      if (seen.insert(x).second) out.push_back(x);
    });
    return out;
  };
  // The instances of `target` and their formulas, in order of discovery.
  auto instancesOf = [&](TermId target, std::vector<std::pair<TermId, Lit>>& out, bool isQuery) {
    VarMap vm(st_.varCount(target), kNone);
    const Mark m = mark();
    uint32_t h = build(target, vm);
    std::vector<TermId> order;
    std::unordered_map<TermId, std::pair<bool, std::vector<std::vector<Lit>>>> sols;
    collect(h, [&](size_t from) {
      TermId inst = toTerm(h);
      auto& s = sols[inst];
      if (s.second.empty() && !s.first) order.push_back(inst);
      if (lits_.size() == from) s.first = true;
      else s.second.emplace_back(lits_.begin() + static_cast<long>(from), lits_.end());
    });
    undo(m);
    for (TermId inst : order) {
      auto& s = sols[inst];
      Lit l = s.first ? 1 : disjunction(s.second);
      if (!st_.ground(inst) && l != 1 && l != -1) {
        fail(isQuery ? "NonGroundQuery" : "NonGroundEvidence",
             std::string(isQuery ? "the query '" : "the evidence '") + st_.str(inst) +
                 "' has a non-ground probabilistic answer");
      }
      if (l == -1) continue;
      out.emplace_back(inst, l);
    }
  };

  // The clause a query/evidence term came from, for error messages.
  auto locate = [&](TermId term) -> const SourceLocation* {
    const Predicate* p = findPredicate(st_.name(term), st_.arity(term));
    if (!p) return nullptr;
    for (uint32_t ci : p->clauses) {
      const Mark m = mark();
      VarMap vm(st_.varCount(term), kNone), cv(db_.clauses[ci].nvars, kNone);
      bool ok = unifyT(build(term, vm), db_.clauses[ci].head, cv);
      undo(m);
      if (ok) return &db_.clauses[ci].location;
    }
    return nullptr;
  };

  std::unordered_set<std::string> queryNames;
  for (TermId q : termsOf(st_.sQuery, 1)) {
    where_ = locate(q);
    TermId target = st_.arg(q, 0);
    bool negated = false;
    while (st_.tag(target) == TermTag::Compound && st_.arity(target) == 1 &&
           (st_.name(target) == st_.sNot || st_.name(target) == st_.sNot2)) {
      negated = !negated;
      target = st_.arg(target, 0);
    }
    std::vector<std::pair<TermId, Lit>> inst;
    instancesOf(target, inst, true);
    if (inst.empty()) {
      std::string name = st_.str(st_.arg(q, 0));
      if (queryNames.insert(name).second) queries_.push_back(QueryItem{name, negated ? 1 : -1});
    }
    for (auto& [term, lit] : inst) {
      TermId shown = term;
      if (negated) shown = st_.compound(st_.sNot, &shown, 1);
      std::string name = st_.str(shown);
      if (queryNames.insert(name).second) queries_.push_back(QueryItem{name, negated ? -lit : lit});
    }
  }
  auto addEvidence = [&](TermId target, bool value) {
    while (st_.tag(target) == TermTag::Compound && st_.arity(target) == 1 &&
           (st_.name(target) == st_.sNot || st_.name(target) == st_.sNot2)) {
      value = !value;
      target = st_.arg(target, 0);
    }
    std::vector<std::pair<TermId, Lit>> inst;
    instancesOf(target, inst, false);
    // evidence against a deterministic atom holds in no world (ProbLog2's
    // InconsistentEvidenceError); said here, where its clause and atom are known
    auto inconsistent = [&](const std::string& atom, bool certainly) {
      fail("InconsistentEvidenceError", "inconsistent evidence: '" + atom + "' is given as " +
                                            (value ? "true" : "false") + " but is certainly " +
                                            (certainly ? "true" : "false"));
    };
    if (inst.empty()) {
      if (value) inconsistent(st_.str(target), false);
      evidence_.push_back(EvidenceEntry{st_.str(target), -1, value});
    }
    for (auto& [term, lit] : inst) {
      if (lit == 1 && !value) inconsistent(st_.str(term), true);
      evidence_.push_back(EvidenceEntry{st_.str(term), lit, value});
    }
  };
  for (TermId e : termsOf(st_.sEvidence, 1)) {
    where_ = locate(e);
    addEvidence(st_.arg(e, 0), true);
  }
  for (TermId e : termsOf(st_.sEvidence, 2)) {
    where_ = locate(e);
    TermId v = st_.arg(e, 1);
    bool value;
    if (v == st_.trueAtom()) value = true;
    else if (v == st_.atom(st_.sFalse)) value = false;
    else fail("InvalidValue", "evidence value must be true or false, not '" + st_.str(v) + "'");
    addEvidence(st_.arg(e, 0), value);
  }

  where_ = nullptr;
  GroundProgram gp = emit(queries_, evidence_);
  stats.tables = tables_.size();
  size_t answers = 0;
  for (const Table& tb : tables_) answers += tb.answers.size();
  stats.answers = answers;
  stats.derivations = derivations_.size();
  stats.cyclicComponents = cyclicComponents_;
  return gp;
}

}  // namespace semap::logic
