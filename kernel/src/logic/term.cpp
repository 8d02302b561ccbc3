// The hash-consed term store and the printer (ProbLog's way of writing
// terms, and a fully bracketed source form for export).

#include "semap/logic/term.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "semap/core/error.hpp"
#include "semap/logic/operators.hpp"

namespace semap::logic {

std::string formatFloat(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  // Python's repr switches to exponent form from 1e16 on; %g does it earlier.
  auto e = s.find('e');
  if (e != std::string::npos) {
    int exponent = std::atoi(s.c_str() + e + 1);
    if (exponent >= 0 && exponent < 16) {
      std::snprintf(buf, sizeof buf, "%.1f", v);
      s = buf;
    } else {
      // Python writes 1e-09 as 1e-09: two exponent digits, as %g does.
      return s;
    }
  }
  if (s.find('.') == std::string::npos && s.find('e') == std::string::npos) s += ".0";
  return s;
}

TermStore::TermStore() : index_(64, Hash{this}, Eq{this}) {
  sNil = symbol("[]");
  sDot = symbol(".");
  sComma = symbol(",");
  sSemicolon = symbol(";");
  sNeck = symbol(":-");
  sArrow = symbol("->");
  sSoftArrow = symbol("*->");
  sNot = symbol("\\+");
  sNot2 = symbol("not");
  sTrue = symbol("true");
  sFalse = symbol("false");
  sFail = symbol("fail");
  sProb = symbol("::");
  sCall = symbol("call");
  sMinus = symbol("-");
  sPlus = symbol("+");
  sColon = symbol(":");
  sBar = symbol("|");
  sCurly = symbol("{}");
  sQuery = symbol("query");
  sEvidence = symbol("evidence");
  sCut = symbol("!");
  sLeftArrow = symbol("<-");
  sEq = symbol("=");
  sSlash = symbol("/");
  sDollarAgg = symbol("$aggregate_term");
  sEmpty = symbol("");
  nil_ = atom(sNil);
  true_ = atom(sTrue);
}

SymbolId TermStore::symbol(std::string_view name) {
  auto it = symbolIndex_.find(std::string(name));
  if (it != symbolIndex_.end()) return it->second;
  auto id = static_cast<SymbolId>(symbols_.size());
  symbols_.emplace_back(name);
  symbolIndex_.emplace(symbols_.back(), id);
  return id;
}

size_t TermStore::Hash::operator()(TermId t) const {
  const Node& n = s->nodes_[t];
  uint64_t h = static_cast<uint64_t>(n.tag) * 0x9E3779B97F4A7C15ull;
  h ^= (static_cast<uint64_t>(n.sym) << 20) ^ n.arity;
  h ^= static_cast<uint64_t>(n.value) * 0xC2B2AE3D27D4EB4Full;
  for (uint32_t i = 0; i < n.arity; ++i) {
    h ^= s->args_[n.args + i] + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  }
  return static_cast<size_t>(h ^ (h >> 29));
}

bool TermStore::Eq::operator()(TermId a, TermId b) const {
  const Node& x = s->nodes_[a];
  const Node& y = s->nodes_[b];
  if (x.tag != y.tag || x.sym != y.sym || x.arity != y.arity || x.value != y.value) return false;
  for (uint32_t i = 0; i < x.arity; ++i)
    if (s->args_[x.args + i] != s->args_[y.args + i]) return false;
  return true;
}

TermId TermStore::intern(Node n, const TermId* args) {
  // Store the candidate at the end, look it up, and take it back when it exists.
  n.args = static_cast<uint32_t>(args_.size());
  n.ground = true;
  n.vars = 0;
  for (uint32_t i = 0; i < n.arity; ++i) {
    args_.push_back(args[i]);
    const Node& a = nodes_[args[i]];
    n.ground = n.ground && a.ground;
    if (a.vars > n.vars) n.vars = a.vars;
  }
  if (n.tag == TermTag::Var) {
    n.ground = false;
    n.vars = static_cast<uint32_t>(n.value) + 1;
  }
  auto id = static_cast<TermId>(nodes_.size());
  nodes_.push_back(n);
  auto it = index_.find(id);
  if (it != index_.end()) {
    nodes_.pop_back();
    args_.resize(n.args);
    return *it;
  }
  index_.insert(id);
  return id;
}

TermId TermStore::atom(SymbolId s) { return intern(Node{TermTag::Atom, true, 0, s, 0, 0, 0}, nullptr); }
TermId TermStore::integer(int64_t v) { return intern(Node{TermTag::Int, true, 0, 0, 0, 0, v}, nullptr); }
TermId TermStore::floating(double v) {
  if (v == 0) v = 0.0;  // one zero
  int64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return intern(Node{TermTag::Float, true, 0, 0, 0, 0, bits}, nullptr);
}
double TermStore::floatValue(TermId t) const {
  double v;
  std::memcpy(&v, &nodes_[t].value, sizeof v);
  return v;
}
TermId TermStore::string(std::string_view text) {
  return intern(Node{TermTag::String, true, 0, symbol(text), 0, 0, 0}, nullptr);
}
TermId TermStore::var(uint32_t index) {
  return intern(Node{TermTag::Var, false, 0, 0, 0, 0, static_cast<int64_t>(index)}, nullptr);
}
TermId TermStore::compound(SymbolId name, const TermId* args, uint32_t arity) {
  if (arity == 0) return atom(name);
  return intern(Node{TermTag::Compound, true, arity, name, 0, 0, 0}, args);
}
TermId TermStore::list(const std::vector<TermId>& items, TermId tail) {
  TermId t = tail;
  for (size_t i = items.size(); i-- > 0;) {
    TermId a[2] = {items[i], t};
    t = compound(sDot, a, 2);
  }
  return t;
}

std::string TermStore::indicator(TermId t) const {
  return symbolName(name(t)) + "/" + std::to_string(arity(t));
}

int TermStore::compare(TermId a, TermId b) const {
  // the last argument is compared by looping, not recursing, so that long
  // lists and s(s(...)) chains take no stack
  for (;;) {
    if (a == b) return 0;
    auto rank = [&](TermId t) {
      switch (tag(t)) {
        case TermTag::Var:
          return 0;
        case TermTag::Int:
        case TermTag::Float:
          return 1;
        case TermTag::Atom:
          return 3;
        case TermTag::String:
          return 4;
        case TermTag::Compound:
          return 5;
      }
      return 6;
    };
    int ra = rank(a), rb = rank(b);
    if (ra != rb) return ra < rb ? -1 : 1;
    switch (tag(a)) {
      case TermTag::Var:
        return varIndex(a) < varIndex(b) ? -1 : varIndex(a) > varIndex(b) ? 1 : 0;
      case TermTag::Int:
      case TermTag::Float: {
        double x = tag(a) == TermTag::Int ? static_cast<double>(intValue(a)) : floatValue(a);
        double y = tag(b) == TermTag::Int ? static_cast<double>(intValue(b)) : floatValue(b);
        if (tag(a) == TermTag::Int && tag(b) == TermTag::Int) {
          return intValue(a) < intValue(b) ? -1 : intValue(a) > intValue(b) ? 1 : 0;
        }
        if (x != y) return x < y ? -1 : 1;
        if (tag(a) != tag(b)) return tag(a) == TermTag::Float ? -1 : 1;
        return 0;
      }
      case TermTag::Atom:
      case TermTag::String: {
        int c = symbolName(name(a)).compare(symbolName(name(b)));
        return c < 0 ? -1 : c > 0 ? 1 : 0;
      }
      case TermTag::Compound: {
        if (arity(a) != arity(b)) return arity(a) < arity(b) ? -1 : 1;
        int c = symbolName(name(a)).compare(symbolName(name(b)));
        if (c != 0) return c < 0 ? -1 : 1;
        const uint32_t last = arity(a) - 1;
        for (uint32_t i = 0; i < last; ++i) {
          int r = compare(arg(a, i), arg(b, i));
          if (r != 0) return r;
        }
        a = arg(a, last);
        b = arg(b, last);
        continue;
      }
    }
    return 0;
  }
}

namespace {
TermId renameWalk(TermStore& s, TermId t, std::vector<int64_t>& map, uint32_t& next) {
  if (s.ground(t)) return t;
  if (s.tag(t) == TermTag::Var) {
    uint32_t v = s.varIndex(t);
    if (map.size() <= v) map.resize(v + 1, -1);
    if (map[v] < 0) map[v] = next++;
    return s.var(static_cast<uint32_t>(map[v]));
  }
  std::vector<TermId> a(s.args(t), s.args(t) + s.arity(t));
  for (auto& x : a) x = renameWalk(s, x, map, next);
  return s.compound(s.name(t), a);
}
}  // namespace

TermId TermStore::normalizeVars(TermId t) {
  std::vector<int64_t> map;
  uint32_t next = 0;
  return renameWalk(*this, t, map, next);
}

TermId TermStore::substitute(TermId t, const std::vector<TermId>& subst) {
  if (ground(t)) return t;
  if (tag(t) == TermTag::Var) return subst[varIndex(t)];
  std::vector<TermId> a(args(t), args(t) + arity(t));
  for (auto& x : a) x = substitute(x, subst);
  return compound(name(t), a);
}

std::string TermStore::quoteAtom(const std::string& n) const {
  if (n == "[]" || n == "!" || n == ";" || n == "{}" || n == ",") return n == "," ? "','" : n;
  bool plain = !n.empty() && n[0] >= 'a' && n[0] <= 'z';
  for (char c : n) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || static_cast<unsigned char>(c) >= 0x80)) {
      plain = false;
    }
  }
  if (plain) return n;
  std::string out = "'";
  for (char c : n) {
    if (c == '\'') out += "\\'";
    else if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else out += c;
  }
  return out + "'";
}

namespace {

// write() recurses once per level of nesting (a list's tail is a loop, not a
// level); past this many levels a term is shown as "..." or, in source form,
// refused, instead of overflowing the stack (a tabled `nat(s(X)) :- nat(X)`
// builds terms a million levels deep).
constexpr int kMaxWriteDepth = kMaxTermNesting;
thread_local int writeDepth = 0;
// set by readable(): brackets that ProbLog's display leaves out, so that the
// text reads back (term_to_atom/2, term_string/2)
thread_local bool writeReadable = false;

struct WriteDepthGuard {
  WriteDepthGuard() { ++writeDepth; }
  ~WriteDepthGuard() { --writeDepth; }
  WriteDepthGuard(const WriteDepthGuard&) = delete;
  WriteDepthGuard& operator=(const WriteDepthGuard&) = delete;
};

}  // namespace

void TermStore::write(std::string& out, TermId t, int maxPrec, bool quoted, bool src) const {
  const WriteDepthGuard guard;
  if (writeDepth > kMaxWriteDepth) {
    if (src)
      throw InputError("a term nests deeper than " + std::to_string(kMaxWriteDepth) +
                       " levels and cannot be written as ProbLog text");
    out += "...";
    return;
  }
  switch (tag(t)) {
    case TermTag::Var: out += (src ? "V" : "X") + std::to_string(varIndex(t)); return;
    case TermTag::Int: {
      int64_t v = intValue(t);
      if (src && v < 0) out += "(" + std::to_string(v) + ")";
      else out += std::to_string(v);
      return;
    }
    case TermTag::Float: {
      double v = floatValue(t);
      std::string f = formatFloat(v);
      if (src && (v < 0 || !std::isfinite(v))) {
        if (std::isnan(v)) f = "nan";
        else if (std::isinf(v)) f = v > 0 ? "inf" : "(-inf)";
        else f = "(" + f + ")";
      }
      out += f;
      return;
    }
    case TermTag::String: {
      if (!quoted) {
        out += symbolName(name(t));
        return;
      }
      out += '"';
      for (char c : symbolName(name(t))) {
        if (c == '"') out += "\\\"";
        else if (c == '\\') out += "\\\\";
        else if (c == '\n') out += "\\n";
        else out += c;
      }
      out += '"';
      return;
    }
    case TermTag::Atom: {
      const std::string& n = symbolName(name(t));
      bool isOp = infixOp(n) || prefixOp(n);
      if (quoted) {
        std::string q = quoteAtom(n);
        if (isOp && maxPrec < 1200 && src) out += "(" + q + ")";
        else out += q;
      } else {
        out += n;
      }
      return;
    }
    case TermTag::Compound: break;
  }
  const std::string& n = symbolName(name(t));
  const uint32_t k = arity(t);
  if (name(t) == sDot && k == 2) {
    out += '[';
    TermId cur = t;
    bool first = true;
    while (tag(cur) == TermTag::Compound && name(cur) == sDot && arity(cur) == 2) {
      if (!first) out += src ? "," : ", ";
      first = false;
      write(out, arg(cur, 0), 999, quoted, src);
      cur = arg(cur, 1);
    }
    if (cur != nil_) {
      out += '|';
      write(out, cur, 999, quoted, src);
    }
    out += ']';
    return;
  }
  if (name(t) == sDollarAgg && k == 2) {  // aggregate head argument f<X>
    write(out, arg(t, 0), 0, quoted, src);
    out += '<';
    write(out, arg(t, 1), 699, quoted, src);
    out += '>';
    return;
  }
  if (name(t) == sCurly && k == 1) {
    out += '{';
    write(out, arg(t, 0), 1200, quoted, src);
    out += '}';
    return;
  }
  if (k == 2) {
    if (const OpDef* op = infixOp(n)) {
      int p = op->priority;
      int lp = op->type == OpType::YFX ? p : p - 1;
      int rp = op->type == OpType::XFY ? p : p - 1;
      bool paren = src ? maxPrec < 1200 || p > maxPrec : p > maxPrec;
      if (!src && name(t) == sComma && maxPrec != 1000 && maxPrec < 1200) paren = true;  // as ProbLog writes it
      // ProbLog writes args bare (c((d, e); f)); readable() brackets one above 999
      if (!src && name(t) != sComma && maxPrec == 999 && (p <= 999 || !writeReadable)) paren = false;
      if (paren) out += '(';
      write(out, arg(t, 0), lp, quoted, src);
      bool alpha = std::isalpha(static_cast<unsigned char>(n[0]));
      if (name(t) == sComma) out += src ? " , " : ", ";
      else if (name(t) == sSemicolon) out += src ? " ; " : "; ";
      else if (alpha || src || n == ":-" || n == "->" || n == "<-" || n == "=>") out += " " + n + " ";
      else out += n;
      std::string right;
      write(right, arg(t, 1), rp, quoted, src);
      // a - -1, not a--1: a symbolic operator before a symbol character would read as one token
      if (!alpha && !right.empty() && !out.empty() && std::strchr("+-*/\\^<>=~:.?@#&$", right[0]) &&
          std::strchr("+-*/\\^<>=~:.?@#&$", out.back()))
        out += ' ';
      out += right;
      if (paren) out += ')';
      return;
    }
  }
  if (k == 1 && name(t) != sMinus && name(t) != sPlus) {
    if (const OpDef* op = prefixOp(n)) {
      int p = op->priority;
      int ap = op->type == OpType::FY ? p : p - 1;
      bool paren = src ? true : p > maxPrec && maxPrec != 999;
      if (paren) out += '(';
      out += n;
      bool alpha = std::isalpha(static_cast<unsigned char>(n[0]));
      if (alpha || src) out += ' ';
      write(out, arg(t, 0), ap, quoted, src);
      if (paren) out += ')';
      return;
    }
  }
  out += quoted ? quoteAtom(n) : n;
  out += '(';
  for (uint32_t i = 0; i < k; ++i) {
    if (i) out += ',';
    write(out, arg(t, i), 999, quoted, src);
  }
  out += ')';
}

std::string TermStore::str(TermId t) const {
  std::string out;
  write(out, t, 1200, true, false);
  return out;
}

std::string TermStore::text(TermId t) const {
  std::string out;
  write(out, t, 1200, false, false);
  return out;
}

std::string TermStore::readable(TermId t) const {
  struct Readable {
    Readable() { writeReadable = true; }
    ~Readable() { writeReadable = false; }
    Readable(const Readable&) = delete;
    Readable& operator=(const Readable&) = delete;
  } mode;
  std::string out;
  write(out, t, 1200, true, false);
  return out;
}

std::string TermStore::source(TermId t) const {
  std::string out;
  write(out, t, 1200, true, true);
  return out;
}

}  // namespace semap::logic
