// The builtins of the ProbLog language that need the machine: unification
// and comparison, type tests, term construction, atoms and strings, lists
// (length, sort, ...), forall and subquery, and the dispatch of every builtin
// call. Arithmetic is in arithmetic.cpp; findall/all, the aggregates,
// clause/2,3 and select_weighted in collect.cpp.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "grounder.hpp"
#include "semap/logic/reader.hpp"

namespace semap::logic {

namespace {

enum B : int {
  bUnify, bNotUnify, bEq, bNotEq, bLt, bGt, bLe, bGe, bCompare, bIs, bNumLt, bNumGt, bNumLe, bNumGe, bNumEq,
  bNumNe, bBetween, bSucc, bPlus, bVar, bNonvar, bAtom, bNumber, bInteger, bFloat, bAtomic, bCompound,
  bCallable, bIsList, bGround, bString, bFunctor, bArg, bUniv, bCopyTerm, bAtomCodes, bAtomChars, bCharCode,
  bAtomLength, bAtomConcat, bNumberCodes, bNumberChars, bAtomNumber, bTermToAtom, bLength, bSort, bMsort,
  bKeysort, bSort4, bFindall, bFindall4, bAll, bAllOrNone, bForall, bClause2, bClause3, bSelectWeighted,
  bSubquery2, bSubquery3, bSubquery5, bAggregate, bMemberchk, bWrite, bNl, bTermVariables, bUnknown,
  bAtomString, bConcat, bNthList, bSumList, bNumlist,
};

const std::vector<std::tuple<const char*, uint32_t, int>>& table() {
  static const std::vector<std::tuple<const char*, uint32_t, int>> t = {
      {"=", 2, bUnify}, {"\\=", 2, bNotUnify}, {"==", 2, bEq}, {"\\==", 2, bNotEq}, {"@<", 2, bLt},
      {"@>", 2, bGt}, {"@=<", 2, bLe}, {"@>=", 2, bGe}, {"compare", 3, bCompare}, {"is", 2, bIs},
      {"<", 2, bNumLt}, {">", 2, bNumGt}, {"=<", 2, bNumLe}, {">=", 2, bNumGe}, {"=:=", 2, bNumEq},
      {"=\\=", 2, bNumNe}, {"between", 3, bBetween}, {"succ", 2, bSucc}, {"plus", 3, bPlus}, {"var", 1, bVar},
      {"nonvar", 1, bNonvar}, {"atom", 1, bAtom}, {"number", 1, bNumber}, {"integer", 1, bInteger},
      {"float", 1, bFloat}, {"atomic", 1, bAtomic}, {"compound", 1, bCompound}, {"callable", 1, bCallable},
      {"is_list", 1, bIsList}, {"ground", 1, bGround}, {"string", 1, bString}, {"functor", 3, bFunctor},
      {"arg", 3, bArg}, {"=..", 2, bUniv}, {"copy_term", 2, bCopyTerm}, {"atom_codes", 2, bAtomCodes},
      {"atom_chars", 2, bAtomChars}, {"char_code", 2, bCharCode}, {"atom_length", 2, bAtomLength},
      {"atom_concat", 3, bAtomConcat}, {"number_codes", 2, bNumberCodes}, {"number_chars", 2, bNumberChars},
      {"atom_number", 2, bAtomNumber}, {"term_to_atom", 2, bTermToAtom}, {"length", 2, bLength},
      {"sort", 2, bSort}, {"msort", 2, bMsort}, {"keysort", 2, bKeysort}, {"sort", 4, bSort4},
      {"findall", 3, bFindall}, {"findall", 4, bFindall4}, {"all", 3, bAll}, {"all_or_none", 3, bAllOrNone},
      {"forall", 2, bForall}, {"clause", 2, bClause2}, {"clause", 3, bClause3},
      {"select_weighted", 5, bSelectWeighted}, {"subquery", 2, bSubquery2}, {"subquery", 3, bSubquery3},
      {"subquery", 5, bSubquery5}, {"$aggregate", 5, bAggregate}, {"memberchk", 2, bMemberchk},
      {"write", 1, bWrite}, {"writeln", 1, bWrite}, {"print", 1, bWrite}, {"nl", 0, bNl},
      {"term_variables", 2, bTermVariables}, {"unknown", 1, bUnknown}, {"atom_string", 2, bAtomString},
      {"concat", 2, bConcat}, {"nth0_det", 3, bNthList}, {"sum_list", 2, bSumList}, {"sumlist", 2, bSumList},
      {"numlist", 3, bNumlist},
  };
  return t;
}

}  // namespace

bool isBuiltinPredicate(const std::string& name, uint32_t arity) {
  for (const auto* t : {&table(), &textBuiltinTable()})
    for (const auto& [n, a, id] : *t)
      if (name == n && arity == a) return true;
  static const std::vector<std::pair<const char*, uint32_t>> control = {
      {",", 2}, {";", 2}, {"->", 2}, {"*->", 2}, {"\\+", 1}, {"not", 1}, {"true", 0}, {"fail", 0},
      {"false", 0}, {"!", 0}, {"once", 1}};
  for (const auto& [n, a] : control)
    if (name == n && arity == a) return true;
  return name == "call" && arity >= 1;
}

void Grounder::initBuiltins() {
  for (const auto* t : {&table(), &textBuiltinTable()})
    for (const auto& [n, a, id] : *t) builtinIds_.emplace(predicateKey(st_.symbol(n), a), id);
}

// ---- term helpers -------------------------------------------------------------

int Grounder::compareH(uint32_t a, uint32_t b) {
  a = deref(a);
  b = deref(b);
  if (a == b) return 0;
  const Cell ca = heap_[a], cb = heap_[b];
  if (ca.tag == GT && cb.tag == GT) return st_.compare(ca.a, cb.a);
  // general case: compare stored forms; variables compare by heap position
  std::vector<uint32_t> va, vb;
  TermId x = toTerm(a, &va), y = toTerm(b, &vb);
  if (va.empty() && vb.empty()) return st_.compare(x, y);
  // map variables to their heap cells for ordering
  std::vector<uint32_t> all = va;
  for (uint32_t v : vb) all.push_back(v);
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  auto rank = [&](uint32_t cell) {
    return static_cast<TermId>(std::lower_bound(all.begin(), all.end(), cell) - all.begin());
  };
  std::vector<TermId> sa, sb;
  for (uint32_t v : va) sa.push_back(st_.var(rank(v)));
  for (uint32_t v : vb) sb.push_back(st_.var(rank(v)));
  return st_.compare(st_.substitute(x, sa), st_.substitute(y, sb));
}

bool Grounder::listItems(uint32_t h, std::vector<uint32_t>& items, uint32_t* tail) {
  items.clear();
  for (;;) {
    h = deref(h);
    const Cell c = heap_[h];
    if (c.tag == GT) {
      TermId t = c.a;
      while (st_.is(t, st_.sDot, 2)) {
        items.push_back(newGT(st_.arg(t, 0)));
        t = st_.arg(t, 1);
      }
      if (tail) *tail = newGT(t);
      return t == st_.nil();
    }
    if (c.tag == STR && c.a == st_.sDot && c.arity == 2) {
      items.push_back(c.b);
      h = c.b + 1;
      continue;
    }
    if (tail) *tail = h;
    return false;
  }
}

uint32_t Grounder::makeList(const std::vector<uint32_t>& items, uint32_t tail) {
  uint32_t t = tail == kNone ? newGT(st_.nil()) : tail;
  for (size_t i = items.size(); i-- > 0;) t = newStruct(st_.sDot, {items[i], t});
  return t;
}

std::string Grounder::textOf(uint32_t h, const char* who) {
  h = deref(h);
  if (heap_[h].tag == REF) fail("InstantiationError", std::string(who) + ": an argument is unbound");
  TermId t = groundTerm(h);
  if (t == kNone) fail("InstantiationError", std::string(who) + ": an argument is not ground");
  switch (st_.tag(t)) {
    case TermTag::Atom:
    case TermTag::String: return st_.symbolName(st_.name(t));
    case TermTag::Int: return std::to_string(st_.intValue(t));
    case TermTag::Float: return formatFloat(st_.floatValue(t));
    default: {
      // a code or char list
      std::vector<uint32_t> items;
      if (listItems(h, items)) {
        std::string s;
        for (uint32_t it : items) {
          TermId x = groundTerm(it);
          if (st_.tag(x) == TermTag::Int) {
            const std::string ch = utf8Encode(st_.intValue(x));
            if (ch.empty())
              fail("RepresentationError",
                   std::string(who) + ": " + std::to_string(st_.intValue(x)) + " is not a character code");
            s += ch;
          } else if (st_.tag(x) == TermTag::Atom)
            s += st_.symbolName(st_.name(x));
          else fail("TypeError", std::string(who) + ": not text: " + st_.str(t));
        }
        return s;
      }
      fail("TypeError", std::string(who) + ": not text: " + st_.str(t));
    }
  }
}

int Grounder::termFromText(uint32_t target, const std::string& text, int32_t next, const Mark& m) {
  std::vector<std::string> names;
  TermId parsed = 0;
  try {
    parsed = readTerm(st_, text, &names);
  } catch (const Error& e) {
    // "<term>:1:4: error: ..." names no file: say it at the call instead
    std::string why = e.what();
    const size_t colon = why.find("error: ");
    if (colon != std::string::npos) why = why.substr(colon + 7);
    why = why.substr(0, why.find('\n'));
    fail("SyntaxError", "cannot read '" + text + "' as a term: " + why);
  }
  VarMap vm(st_.varCount(parsed), kNone);
  return proceed(unify(target, build(parsed, vm)), next, m);
}

// ---- dispatch ---------------------------------------------------------------

int Grounder::callBuiltin(uint32_t h, SymbolId name, uint32_t arity, const Goal& g) {
  const int id = builtinIds_.at(predicateKey(name, arity));
  if (id >= kTextBuiltinBase) return callTextBuiltin(h, id, g);
  auto A = [&](uint32_t i) { return argOf(h, i); };
  const Mark m = mark();
  const int32_t next = g.next;
  auto typeTest = [&](auto pred) {
    uint32_t x = deref(A(0));
    const Cell c = heap_[x];
    return proceed(pred(c), next, m);
  };
  auto gtTag = [&](const Cell& c, TermTag t) { return c.tag == GT && st_.tag(c.a) == t; };
  auto numCmp = [&](auto cmp) {
    Num x = eval(A(0)), y = eval(A(1));
    bool r = (x.isInt && y.isInt) ? cmp(x.i, y.i) : cmp(x.value(), y.value());
    return proceed(r, next, m);
  };
  switch (id) {
    case bUnify: return proceed(unify(A(0), A(1)), next, m);
    case bNotUnify: {
      bool u = unify(A(0), A(1));
      undo(m);
      return u ? -1 : solve(next);
    }
    case bEq: return proceed(compareH(A(0), A(1)) == 0, next, m);
    case bNotEq: return proceed(compareH(A(0), A(1)) != 0, next, m);
    case bLt: return proceed(compareH(A(0), A(1)) < 0, next, m);
    case bGt: return proceed(compareH(A(0), A(1)) > 0, next, m);
    case bLe: return proceed(compareH(A(0), A(1)) <= 0, next, m);
    case bGe: return proceed(compareH(A(0), A(1)) >= 0, next, m);
    case bCompare: {
      int c = compareH(A(1), A(2));
      return proceed(unifyGT(A(0), st_.atom(c < 0 ? "<" : c > 0 ? ">" : "=")), next, m);
    }
    case bIs: return proceed(unify(A(0), numCell(eval(A(1)))), next, m);
    case bNumLt: return numCmp([](auto a, auto b) { return a < b; });
    case bNumGt: return numCmp([](auto a, auto b) { return a > b; });
    case bNumLe: return numCmp([](auto a, auto b) { return a <= b; });
    case bNumGe: return numCmp([](auto a, auto b) { return a >= b; });
    case bNumEq: return numCmp([](auto a, auto b) { return a == b; });
    case bNumNe: return numCmp([](auto a, auto b) { return a != b; });
    case bBetween: {
      Num lo = eval(A(0));
      uint32_t hiCell = deref(A(1));
      int64_t hi;
      TermId hiT = groundTerm(hiCell);
      if (hiT != kNone && st_.tag(hiT) == TermTag::Atom &&
          (st_.symbolName(st_.name(hiT)) == "inf" || st_.symbolName(st_.name(hiT)) == "infinite"))
        hi = INT64_MAX;
      else hi = eval(hiCell).i;
      if (!lo.isInt) fail("TypeError", "between/3 needs integers");
      uint32_t x = deref(A(2));
      if (heap_[x].tag != REF) {
        Num v = eval(x);
        return proceed(v.isInt && v.i >= lo.i && v.i <= hi, next, m);
      }
      for (int64_t v = lo.i; v <= hi; ++v) {
        const Mark mm = mark();
        bind(x, newGT(st_.integer(v)));
        int r = solve(next);
        undo(mm);
        if (r != -1) return r;
        if (v == INT64_MAX) break;
      }
      return -1;
    }
    case bSucc: {
      uint32_t x = deref(A(0)), y = deref(A(1));
      if (heap_[x].tag != REF) {
        Num v = eval(x);
        if (!v.isInt || v.i < 0) fail("TypeError", "succ/2 needs a natural number");
        if (v.i == INT64_MAX) fail("EvaluationError", "integer overflow in 'succ/2'");
        return proceed(unify(y, numCell(Num{true, v.i + 1, 0})), next, m);
      }
      Num v = eval(y);
      if (!v.isInt) fail("TypeError", "succ/2 needs integers");
      if (v.i <= 0) return -1;
      return proceed(unify(x, numCell(Num{true, v.i - 1, 0})), next, m);
    }
    case bPlus: {
      uint32_t x = deref(A(0)), y = deref(A(1)), z = deref(A(2));
      if (heap_[z].tag == REF) {
        Num a = eval(x), b = eval(y);
        return proceed(unify(z, numCell(evalCompound(st_.sPlus, 2, std::vector<Num>{a, b}.data()))), next, m);
      }
      Num c = eval(z);
      if (heap_[y].tag == REF)
        return proceed(unify(y, numCell(evalCompound(st_.sMinus, 2, std::vector<Num>{c, eval(x)}.data()))), next, m);
      if (heap_[x].tag == REF)
        return proceed(unify(x, numCell(evalCompound(st_.sMinus, 2, std::vector<Num>{c, eval(y)}.data()))), next, m);
      Num s = evalCompound(st_.sPlus, 2, std::vector<Num>{eval(x), eval(y)}.data());
      return proceed(s.value() == c.value(), next, m);
    }
    case bVar: return typeTest([&](const Cell& c) { return c.tag == REF; });
    case bNonvar: return typeTest([&](const Cell& c) { return c.tag != REF; });
    case bAtom: return typeTest([&](const Cell& c) { return gtTag(c, TermTag::Atom); });
    case bNumber:
      return typeTest([&](const Cell& c) { return gtTag(c, TermTag::Int) || gtTag(c, TermTag::Float); });
    case bInteger: return typeTest([&](const Cell& c) { return gtTag(c, TermTag::Int); });
    case bFloat: return typeTest([&](const Cell& c) { return gtTag(c, TermTag::Float); });
    case bString: return typeTest([&](const Cell& c) { return gtTag(c, TermTag::String); });
    case bAtomic:
      return typeTest([&](const Cell& c) { return c.tag == GT && st_.tag(c.a) != TermTag::Compound; });
    case bCompound: return typeTest([&](const Cell& c) { return c.tag == STR || gtTag(c, TermTag::Compound); });
    case bCallable:
      return typeTest([&](const Cell& c) {
        return c.tag == STR || gtTag(c, TermTag::Compound) || gtTag(c, TermTag::Atom);
      });
    case bIsList: {
      std::vector<uint32_t> items;
      uint32_t tail = kNone;
      bool proper = listItems(A(0), items, &tail);
      // ProbLog's is_list accepts a list with an unbound tail
      return proceed(proper || isVar(tail), next, m);
    }
    case bGround: return proceed(groundTerm(A(0)) != kNone, next, m);
    case bFunctor: {
      uint32_t t = deref(A(0));
      if (heap_[t].tag != REF) {
        SymbolId n;
        uint32_t k;
        TermId nameT;
        if (isCallable(t, n, k)) nameT = st_.atom(n);
        else nameT = heap_[t].a, k = 0;
        return proceed(unifyGT(A(1), nameT) && unifyGT(A(2), st_.integer(k)), next, m);
      }
      TermId nT = groundTerm(A(1));
      Num k = eval(A(2));
      if (nT == kNone) fail("InstantiationError", "functor/3: the name is unbound");
      if (!k.isInt) fail("TypeError", "functor/3: the arity must be an integer");
      if (k.i < 0) fail("DomainError", "functor/3: the arity " + std::to_string(k.i) + " is negative");
      if (k.i > kMaxArity)
        fail("GroundingError", "functor/3: an arity of " + std::to_string(k.i) + " is more than " +
                                   std::to_string(kMaxArity) + ", the most a term may have");
      if (k.i == 0) return proceed(unify(t, newGT(nT)), next, m);
      if (st_.tag(nT) != TermTag::Atom) fail("TypeError", "functor/3: the name must be an atom");
      std::vector<uint32_t> args;
      for (int64_t i = 0; i < k.i; ++i) args.push_back(newVar());
      return proceed(unify(t, newStruct(st_.name(nT), args)), next, m);
    }
    case bArg: {
      uint32_t t = deref(A(1));
      SymbolId n;
      uint32_t k;
      if (!isCallable(t, n, k) || k == 0) fail("TypeError", "arg/3: the term is not compound");
      uint32_t nc = deref(A(0));
      if (heap_[nc].tag != REF) {
        Num i = eval(nc);
        if (i.i < 1 || i.i > k) return proceed(false, next, m);
        return proceed(unify(A(2), argOf(t, static_cast<uint32_t>(i.i - 1))), next, m);
      }
      for (uint32_t i = 0; i < k; ++i) {
        const Mark mm = mark();
        bool ok = unify(nc, newGT(st_.integer(i + 1))) && unify(A(2), argOf(t, i));
        int r = ok ? solve(next) : -1;
        undo(mm);
        if (r != -1) return r;
      }
      return -1;
    }
    case bUniv: {
      uint32_t t = deref(A(0));
      if (heap_[t].tag != REF) {
        SymbolId n;
        uint32_t k;
        std::vector<uint32_t> items;
        if (isCallable(t, n, k)) {
          items.push_back(newGT(st_.atom(n)));
          for (uint32_t i = 0; i < k; ++i) items.push_back(argOf(t, i));
        } else {
          items.push_back(t);
        }
        return proceed(unify(A(1), makeList(items)), next, m);
      }
      std::vector<uint32_t> items;
      if (!listItems(A(1), items) || items.empty()) fail("InstantiationError", "=../2: the list is not proper");
      TermId head = groundTerm(items[0]);
      if (head == kNone) fail("InstantiationError", "=../2: the functor is unbound");
      if (items.size() == 1) return proceed(unify(t, items[0]), next, m);
      if (st_.tag(head) != TermTag::Atom) fail("TypeError", "=../2: the functor must be an atom");
      if (items.size() - 1 > static_cast<size_t>(kMaxArity))
        fail("GroundingError", "=../2: " + std::to_string(items.size() - 1) + " arguments are more than " +
                                   std::to_string(kMaxArity) + ", the most a term may have");
      std::vector<uint32_t> args(items.begin() + 1, items.end());
      return proceed(unify(t, newStruct(st_.name(head), args)), next, m);
    }
    case bCopyTerm: {
      TermId t = toTerm(A(0));
      VarMap vm(st_.varCount(t), kNone);
      return proceed(unify(A(1), build(t, vm)), next, m);
    }
    case bTermVariables: {
      std::vector<uint32_t> vars;
      toTerm(A(0), &vars);
      return proceed(unify(A(1), makeList(vars)), next, m);
    }
    case bAtomCodes:
    case bAtomChars:
    case bNumberCodes:
    case bNumberChars: {
      const bool chars = id == bAtomChars || id == bNumberChars;
      const bool number = id == bNumberCodes || id == bNumberChars;
      const char* who = id == bAtomCodes     ? "atom_codes/2"
                        : id == bAtomChars   ? "atom_chars/2"
                        : id == bNumberCodes ? "number_codes/2"
                                             : "number_chars/2";
      uint32_t a = deref(A(0));
      if (heap_[a].tag != REF) {
        std::string s = textOf(a, who);
        std::vector<uint32_t> items;
        for (const std::string& cp : codePoints(s))  // by code points, as atom_length/2 counts
          items.push_back(chars ? newGT(st_.atom(cp)) : newGT(st_.integer(codeOf(cp))));
        return proceed(unify(A(1), makeList(items)), next, m);
      }
      std::string s = listText(A(1), who);
      TermId v;
      if (number) {
        try {
          v = readTerm(st_, s);
        } catch (const Error&) {
          fail("SyntaxError", "not a number: '" + s + "'");
        }
        if (!st_.isNumber(v)) fail("SyntaxError", "not a number: '" + s + "'");
      } else {
        v = st_.atom(s);
      }
      return proceed(unifyGT(a, v), next, m);
    }
    case bCharCode: {
      uint32_t a = deref(A(0));
      if (heap_[a].tag != REF) {
        const std::vector<std::string> cps = codePoints(textOf(a, "char_code/2"));
        if (cps.size() != 1) fail("TypeError", "char_code/2: '" + textOf(a, "char_code/2") + "' is not one character");
        return proceed(unifyGT(A(1), st_.integer(codeOf(cps[0]))), next, m);
      }
      Num c = eval(A(1));
      const std::string ch = c.isInt ? utf8Encode(c.i) : std::string();
      if (ch.empty())
        fail("RepresentationError", "char_code/2: " + formatFloat(c.value()) + " is not a character code");
      return proceed(unifyGT(a, st_.atom(ch)), next, m);
    }
    case bAtomLength: {
      std::string s = textOf(A(0), "atom_length/2");
      int64_t n = 0;
      for (unsigned char c : s)
        if ((c & 0xC0) != 0x80) ++n;
      return proceed(unifyGT(A(1), st_.integer(n)), next, m);
    }
    case bAtomString: {
      uint32_t a = deref(A(0));
      if (heap_[a].tag != REF) return proceed(unifyGT(A(1), st_.string(textOf(a, "atom_string/2"))), next, m);
      return proceed(unifyGT(a, st_.atom(textOf(A(1), "atom_string/2"))), next, m);
    }
    case bConcat: {
      std::vector<uint32_t> items;
      if (!listItems(A(0), items)) fail("InstantiationError", "concat/2: not a proper list");
      std::string s;
      for (uint32_t it : items) s += textOf(it, "concat/2");
      return proceed(unifyGT(A(1), st_.atom(s)), next, m);
    }
    case bAtomConcat: {
      uint32_t a = deref(A(0)), b = deref(A(1));
      if (heap_[a].tag != REF && heap_[b].tag != REF) {
        std::string s = textOf(a, "atom_concat/3") + textOf(b, "atom_concat/3");
        return proceed(unifyGT(A(2), st_.atom(s)), next, m);
      }
      std::string whole = textOf(A(2), "atom_concat/3");
      for (size_t i = 0; i <= whole.size(); ++i) {
        const Mark mm = mark();
        bool ok = unifyGT(a, st_.atom(whole.substr(0, i))) && unifyGT(b, st_.atom(whole.substr(i)));
        int r = ok ? solve(next) : -1;
        undo(mm);
        if (r != -1) return r;
      }
      return -1;
    }
    case bAtomNumber: {
      uint32_t a = deref(A(0));
      if (heap_[a].tag != REF) {
        std::string s = textOf(a, "atom_number/2");
        TermId v;
        try {
          v = readTerm(st_, s);
        } catch (const Error&) {
          return proceed(false, next, m);
        }
        return proceed(st_.isNumber(v) && unifyGT(A(1), v), next, m);
      }
      TermId n = groundTerm(A(1));
      if (n == kNone) fail("InstantiationError", "atom_number/2: both arguments unbound");
      return proceed(unifyGT(a, st_.atom(st_.str(n))), next, m);
    }
    case bTermToAtom: {
      uint32_t t = deref(A(0));
      if (heap_[t].tag != REF) return proceed(unifyGT(A(1), st_.atom(st_.readable(toTerm(t)))), next, m);
      return termFromText(t, textOf(A(1), "term_to_atom/2"), next, m);
    }
    case bLength: {
      std::vector<uint32_t> items;
      uint32_t tail = kNone;
      if (listItems(A(0), items, &tail)) return proceed(unifyGT(A(1), st_.integer(static_cast<int64_t>(items.size()))), next, m);
      if (!isVar(tail)) return proceed(false, next, m);
      uint32_t nc = deref(A(1));
      if (heap_[nc].tag == REF) fail("InstantiationError", "length/2 of a partial list with an unbound length");
      Num n = eval(nc);
      if (!n.isInt || n.i < static_cast<int64_t>(items.size())) return proceed(false, next, m);
      if (static_cast<uint64_t>(n.i) - items.size() >= options_.maxAnswers)
        fail("GroundingError", "length/2 of a list of more than " + std::to_string(options_.maxAnswers) + " elements");
      std::vector<uint32_t> fresh;
      for (int64_t i = static_cast<int64_t>(items.size()); i < n.i; ++i) fresh.push_back(newVar());
      return proceed(unify(tail, makeList(fresh)), next, m);
    }
    case bSort:
    case bMsort:
    case bKeysort:
    case bSort4: {
      const uint32_t in = id == bSort4 ? A(2) : A(0);
      const uint32_t outc = id == bSort4 ? A(3) : A(1);
      std::vector<uint32_t> items;
      if (!listItems(in, items)) fail("InstantiationError", "sort/2 of a partial list");
      int64_t key = 0;
      std::string order = "@=<";
      if (id == bSort4) {
        key = eval(A(0)).i;
        order = textOf(A(1), "sort/4");
      }
      auto keyOf = [&](uint32_t x) -> uint32_t {
        if (id == bKeysort) return argOf(x, 0);
        if (key > 0) return argOf(x, static_cast<uint32_t>(key - 1));
        return x;
      };
      auto less = [&](uint32_t a, uint32_t b) {
        int c = compareH(keyOf(a), keyOf(b));
        return (order == "@>=" || order == "@>") ? c > 0 : c < 0;
      };
      std::stable_sort(items.begin(), items.end(), less);
      if (id == bSort || (id == bSort4 && (order == "@<" || order == "@>"))) {
        std::vector<uint32_t> uniq;
        for (uint32_t x : items)
          if (uniq.empty() || compareH(keyOf(uniq.back()), keyOf(x)) != 0) uniq.push_back(x);
        items.swap(uniq);
      }
      return proceed(unify(outc, makeList(items)), next, m);
    }
    case bMemberchk: {
      std::vector<uint32_t> items;
      uint32_t tail = kNone;
      listItems(A(1), items, &tail);
      for (uint32_t x : items) {
        if (unify(A(0), x)) return proceed(true, next, m);
        undo(m);
      }
      return -1;
    }
    case bSumList: {
      std::vector<uint32_t> items;
      if (!listItems(A(0), items)) fail("InstantiationError", "sum_list/2 of a partial list");
      Num acc{true, 0, 0};
      for (uint32_t x : items) {
        Num v = eval(x);
        acc = evalCompound(st_.sPlus, 2, std::vector<Num>{acc, v}.data());
      }
      return proceed(unify(A(1), numCell(acc)), next, m);
    }
    case bNumlist: {
      Num lo = eval(A(0)), hi = eval(A(1));
      if (!lo.isInt || !hi.isInt) fail("TypeError", "numlist/3 needs integers");
      std::vector<uint32_t> items;
      if (lo.i <= hi.i && static_cast<uint64_t>(hi.i) - static_cast<uint64_t>(lo.i) >= options_.maxAnswers)
        fail("GroundingError", "numlist/3 of more than " + std::to_string(options_.maxAnswers) + " numbers");
      for (int64_t v = lo.i; lo.i <= hi.i; ++v) {
        items.push_back(newGT(st_.integer(v)));
        if (v == hi.i) break;
      }
      return proceed(unify(A(2), makeList(items)), next, m);
    }
    case bNthList: return proceed(false, next, m);
    case bFindall: return findall(A(0), A(1), A(2), next, true, "findall/3");
    case bFindall4: {
      // findall/4: the list of solutions followed by Tail
      uint32_t res = newVar();
      int32_t k = pushGoal(newStruct(st_.symbol("append"), {res, A(3), A(2)}), g.barrier, next);
      return findall(A(0), A(1), res, k, true, "findall/4");
    }
    case bAll: return findall(A(0), A(1), A(2), next, false, "all/3");
    case bAllOrNone: return findall(A(0), A(1), A(2), next, true, "all_or_none/3");
    case bForall: {
      // forall(C, A) :- \+ (C, \+ A)
      uint32_t inner = newStruct(st_.sNot, {A(1)});
      uint32_t conj = newStruct(st_.sComma, {A(0), inner});
      return negation(conj, next);
    }
    case bClause2: return clauseBuiltin(A(0), A(1), kNone, next);
    case bClause3: return clauseBuiltin(A(0), A(1), A(2), next);
    case bSelectWeighted: return selectWeighted(A(0), A(1), A(2), A(3), A(4), next);
    case bSubquery2: return subquery(g, 2);
    case bSubquery3: return subquery(g, 3);
    case bSubquery5: return subquery(g, 5);
    case bAggregate: return aggregate(g);
    case bWrite: {
      std::fprintf(stderr, "%s", show(A(0)).c_str());
      if (st_.symbolName(name) == "writeln") std::fprintf(stderr, "\n");
      return solve(next);
    }
    case bNl: std::fprintf(stderr, "\n"); return solve(next);
    case bUnknown: {
      TermId v = groundTerm(A(0));
      if (v != kNone && st_.tag(v) == TermTag::Atom) options_.unknownFails = st_.symbolName(st_.name(v)) == "fail";
      return solve(next);
    }
    default: break;
  }
  fail("GroundingError", "builtin '" + st_.symbolName(name) + "/" + std::to_string(arity) + "' is not implemented");
}

}  // namespace semap::logic
