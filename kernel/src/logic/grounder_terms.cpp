// The grounding machine's term heap: cells and the trail, building and
// reading back terms, and unification of heap cells with each other and with
// stored terms (templates, whose variables a VarMap binds).

#include "grounder.hpp"

#include <algorithm>

namespace semap::logic {

// ---- heap ---------------------------------------------------------------

uint32_t Grounder::newVar() {
  auto i = static_cast<uint32_t>(heap_.size());
  heap_.push_back(Cell{REF, 0, i, 0});
  return i;
}

uint32_t Grounder::newGT(TermId t) {
  auto i = static_cast<uint32_t>(heap_.size());
  heap_.push_back(Cell{GT, 0, t, 0});
  return i;
}

uint32_t Grounder::slotFor(uint32_t x) {
  x = deref(x);
  if (heap_[x].tag == REF) return x;  // marker: make a REF to it
  return kNone;
}

uint32_t Grounder::newStruct(SymbolId name, const std::vector<uint32_t>& args) {
  if (args.size() > static_cast<size_t>(kMaxArity))
    fail("GroundingError",
         "a term of " + std::to_string(args.size()) + " arguments: at most " + std::to_string(kMaxArity));
  auto s = static_cast<uint32_t>(heap_.size());
  heap_.push_back(Cell{STR, static_cast<uint16_t>(args.size()), name, s + 1});
  for (uint32_t a : args) {
    uint32_t d = deref(a);
    if (heap_[d].tag == REF) heap_.push_back(Cell{REF, 0, d, 0});
    else heap_.push_back(heap_[d]);
  }
  return s;
}

void Grounder::bind(uint32_t var, uint32_t target) {
  heap_[var].a = target;
  trail_.push_back(var);
}

void Grounder::undo(const Mark& m) {
  while (trail_.size() > m.trail) {
    uint32_t v = trail_.back();
    trail_.pop_back();
    heap_[v].a = v;
  }
  if (heap_.size() > m.heap) heap_.resize(m.heap);
}

// Terms are finite (ProbLog's Herbrand semantics): a variable is never bound
// to a term that holds it, so X = f(X) fails, as unify_with_occurs_check does.
// Without the check such a binding made a cyclic term, and everything that
// walks terms (printing, comparing, copying, the tables) recursed for ever.
bool Grounder::occurs(uint32_t var, uint32_t term) {
  std::vector<uint32_t>& stack = occursStack_;
  stack.clear();
  stack.push_back(term);
  // argument blocks already walked, stamped with this call's epoch: a term
  // built with sharing (X1 = f(X0, X0), X2 = f(X1, X1), ...) is walked once
  // per block, not once per path
  if (occursMark_.size() < heap_.size()) occursMark_.resize(heap_.size(), 0);
  if (++occursEpoch_ == 0) {
    std::fill(occursMark_.begin(), occursMark_.end(), 0);
    occursEpoch_ = 1;
  }
  while (!stack.empty()) {
    const uint32_t x = deref(stack.back());
    stack.pop_back();
    if (x == var) return true;
    const Cell& c = heap_[x];
    if (c.tag != STR) continue;  // an unbound other variable, or a ground stored term
    if (occursMark_[c.b] == occursEpoch_) continue;
    occursMark_[c.b] = occursEpoch_;
    for (uint32_t i = 0; i < c.arity; ++i) stack.push_back(c.b + i);
  }
  return false;
}

bool Grounder::unifyGT(uint32_t h, TermId t) {
  h = deref(h);
  const Cell c = heap_[h];
  if (c.tag == REF) {
    bind(h, newGT(t));
    return true;
  }
  if (c.tag == GT) return c.a == t;
  if (st_.tag(t) != TermTag::Compound || st_.name(t) != c.a || st_.arity(t) != c.arity) return false;
  for (uint32_t i = 0; i < c.arity; ++i)
    if (!unifyGT(c.b + i, st_.arg(t, i))) return false;
  return true;
}

bool Grounder::unify(uint32_t a, uint32_t b) {
  a = deref(a);
  b = deref(b);
  if (a == b) return true;
  const Cell ca = heap_[a], cb = heap_[b];
  if (ca.tag == REF) {
    if (cb.tag == STR && occurs(a, b)) return false;
    bind(a, b);
    return true;
  }
  if (cb.tag == REF) {
    if (ca.tag == STR && occurs(b, a)) return false;
    bind(b, a);
    return true;
  }
  if (ca.tag == GT && cb.tag == GT) return ca.a == cb.a;
  if (ca.tag == GT) return unifyGT(b, ca.a);
  if (cb.tag == GT) return unifyGT(a, cb.a);
  if (ca.a != cb.a || ca.arity != cb.arity) return false;
  for (uint32_t i = 0; i < ca.arity; ++i)
    if (!unify(ca.b + i, cb.b + i)) return false;
  return true;
}

bool Grounder::unifyTT(TermId g, TermId tmpl, VarMap& vm) {
  if (st_.ground(tmpl)) return g == tmpl;
  if (st_.tag(tmpl) == TermTag::Var) {
    uint32_t k = st_.varIndex(tmpl);
    if (vm[k] == kNone) {
      vm[k] = newGT(g);
      return true;
    }
    return unifyGT(vm[k], g);
  }
  if (st_.tag(g) != TermTag::Compound || st_.name(g) != st_.name(tmpl) || st_.arity(g) != st_.arity(tmpl))
    return false;
  for (uint32_t i = 0; i < st_.arity(g); ++i)
    if (!unifyTT(st_.arg(g, i), st_.arg(tmpl, i), vm)) return false;
  return true;
}

bool Grounder::unifyT(uint32_t h, TermId tmpl, VarMap& vm) {
  if (st_.ground(tmpl)) return unifyGT(h, tmpl);
  if (st_.tag(tmpl) == TermTag::Var) {
    uint32_t k = st_.varIndex(tmpl);
    if (vm[k] == kNone) {
      vm[k] = h;
      return true;
    }
    return unify(vm[k], h);
  }
  h = deref(h);
  const Cell c = heap_[h];
  if (c.tag == REF) {
    const uint32_t built = build(tmpl, vm);
    if (occurs(h, built)) return false;  // the template's variables hold h
    bind(h, built);
    return true;
  }
  if (c.tag == GT) return unifyTT(c.a, tmpl, vm);
  if (c.a != st_.name(tmpl) || c.arity != st_.arity(tmpl)) return false;
  for (uint32_t i = 0; i < c.arity; ++i)
    if (!unifyT(c.b + i, st_.arg(tmpl, i), vm)) return false;
  return true;
}

uint32_t Grounder::build(TermId tmpl, VarMap& vm) {
  if (st_.ground(tmpl)) return newGT(tmpl);
  if (st_.tag(tmpl) == TermTag::Var) {
    uint32_t k = st_.varIndex(tmpl);
    if (vm[k] == kNone) vm[k] = newVar();
    return vm[k];
  }
  const uint32_t n = st_.arity(tmpl);
  if (n > kMaxArity)
    fail("GroundingError", "a term of " + std::to_string(n) + " arguments: at most " + std::to_string(kMaxArity));
  auto s = static_cast<uint32_t>(heap_.size());
  heap_.push_back(Cell{STR, static_cast<uint16_t>(n), st_.name(tmpl), s + 1});
  for (uint32_t i = 0; i < n; ++i) heap_.push_back(Cell{REF, 0, s + 1 + i, 0});
  for (uint32_t i = 0; i < n; ++i) {
    TermId a = st_.arg(tmpl, i);
    uint32_t slot = s + 1 + i;
    if (st_.ground(a)) {
      heap_[slot] = Cell{GT, 0, a, 0};
    } else if (st_.tag(a) == TermTag::Var) {
      uint32_t k = st_.varIndex(a);
      if (vm[k] == kNone) vm[k] = slot;  // the slot itself is the fresh variable
      else heap_[slot] = Cell{REF, 0, vm[k], 0};
    } else {
      uint32_t sub = build(a, vm);
      heap_[slot] = heap_[sub];
    }
  }
  return s;
}

TermId Grounder::toTermRec(uint32_t h, std::vector<uint32_t>& vars) {
  h = deref(h);
  const Cell c = heap_[h];
  if (c.tag == GT) return c.a;
  if (c.tag == REF) {
    constexpr size_t kLinear = 16;  // beyond, a map: a list of n fresh variables is not O(n^2)
    if (vars.size() < kLinear) {
      for (size_t i = 0; i < vars.size(); ++i)
        if (vars[i] == h) return st_.var(static_cast<uint32_t>(i));
    } else {
      if (varSlots_.empty())
        for (size_t i = 0; i < vars.size(); ++i) varSlots_.emplace(vars[i], static_cast<uint32_t>(i));
      auto it = varSlots_.find(h);
      if (it != varSlots_.end()) return st_.var(it->second);
      varSlots_.emplace(h, static_cast<uint32_t>(vars.size()));
    }
    vars.push_back(h);
    ++varsStored_;
    return st_.var(static_cast<uint32_t>(vars.size() - 1));
  }
  TermId small[8];
  std::vector<TermId> big;
  TermId* args = small;
  if (c.arity > 8) {
    big.resize(c.arity);
    args = big.data();
  }
  for (uint32_t i = 0; i < c.arity; ++i) args[i] = toTermRec(c.b + i, vars);
  return st_.compound(c.a, args, c.arity);
}

TermId Grounder::toTerm(uint32_t h, std::vector<uint32_t>* vars) {
  std::vector<uint32_t> local;
  std::vector<uint32_t>& v = vars ? *vars : local;
  v.clear();
  if (!varSlots_.empty()) varSlots_.clear();
  return toTermRec(h, v);
}

bool Grounder::isCallable(uint32_t h, SymbolId& name, uint32_t& arity) const {
  h = deref(h);
  const Cell& c = heap_[h];
  if (c.tag == STR) {
    name = c.a;
    arity = c.arity;
    return true;
  }
  if (c.tag == GT && st_.callable(c.a)) {
    name = st_.name(c.a);
    arity = st_.arity(c.a);
    return true;
  }
  return false;
}

uint32_t Grounder::argOf(uint32_t h, uint32_t i) {
  h = deref(h);
  const Cell c = heap_[h];
  if (c.tag == STR) return c.b + i;
  return newGT(st_.arg(c.a, i));
}

TermId Grounder::groundTerm(uint32_t h) {
  h = deref(h);
  if (heap_[h].tag == GT) return heap_[h].a;
  TermId t = toTerm(h);
  return st_.ground(t) ? t : kNone;
}

std::string Grounder::show(uint32_t h) { return st_.str(toTerm(h)); }

std::string Grounder::showText(uint32_t h) { return st_.text(toTerm(h)); }

const SourceLocation* Grounder::errorSite(SourceLocation& storage, std::string& note) {
  // an explicit location (an AD's probabilities, a query) set since the
  // innermost clause was entered wins
  if (contexts_.empty() || where_ != &contexts_.back().clause->location) return where_;
  for (size_t i = contexts_.size(); i-- > 0;) {
    const Context& c = contexts_[i];
    if (c.clause->library) {  // report at the user's call into the library
      note = st_.symbolName(st_.name(c.clause->head)) + "/" + std::to_string(st_.arity(c.clause->head));
      continue;
    }
    if (c.calls > 0 && c.clause->sites && c.vars) {
      // the written goal that, built with the clause's bindings, is the goal
      // called (== : the same variables): goals before arguments, the last
      // call first
      const uint32_t n = std::min<uint32_t>(c.calls, static_cast<uint32_t>(c.recent.size()));
      for (const bool goalsFirst : {true, false})
        for (uint32_t k = 0; k < n; ++k) {
          const uint32_t goal = c.recent[(c.calls - 1 - k) % c.recent.size()];
          for (const TermSite& site : *c.clause->sites)
            if (site.goal == goalsFirst && compareH(build(site.term, *c.vars), goal) == 0) {
              storage = SourceLocation{c.clause->location.file, site.line, site.column, 1};
              return &storage;
            }
        }
    }
    return &c.clause->location;
  }
  return where_;
}

void Grounder::fail(const std::string& kind, const std::string& message) {
  SourceLocation storage;
  std::string inLibrary;
  const SourceLocation* where = errorSite(storage, inLibrary);
  const std::string said = inLibrary.empty() ? message : message + " (inside the library's " + inLibrary + ")";
  if (!where || where->line <= 0) throw LogicError(kind, "error: " + said + " (" + kind + ")");
  // rendered as every other diagnostic, with the clause's line and a caret
  // when its file can be read (a world file's knowledge block stands at the
  // same lines in the program compiled from it)
  DiagnosticSink sink;
  sink.addSourceIfReadable(where->file);
  sink.error(*where, said + " (" + kind + ")");
  const std::string text = sink.renderMessage();
  throw LogicError(kind, text);
}

}  // namespace semap::logic
