#pragma once
/// @file Prolog terms for the logic engine: one hash-consed, append-only
/// store of interned symbols and terms addressed by 32-bit ids. Equal terms
/// have equal ids, so table keys and ground-atom identity are id compares.
/// Variables in stored terms are numbered (`Var` with an index): a stored
/// term with variables is a template (a clause, a call pattern, an answer).

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace semap::logic {

/// The deepest nesting (brackets, arguments, operator operands; a list's tail
/// does not count) that the reader accepts and the writer writes out in full.
/// Both recurse once per level: 2 000 levels leave a tenfold margin on an
/// 8 MB stack in a release build and fit under AddressSanitizer.
constexpr int kMaxTermNesting = 2000;

/// Id of an interned symbol (atom name, functor name or string text).
using SymbolId = uint32_t;
/// Id of a stored (hash-consed) term.
using TermId = uint32_t;

/// The kind of a stored term.
enum class TermTag : uint8_t { Var, Atom, Int, Float, String, Compound };

/// Interned symbols and hash-consed terms; ids stay valid for the store's life.
class TermStore {
 public:
  TermStore();

  /// Interns a symbol name.
  SymbolId symbol(std::string_view name);
  /// The text of a symbol.
  const std::string& symbolName(SymbolId s) const { return symbols_[s]; }

  /// The atom `name`.
  TermId atom(std::string_view name) { return atom(symbol(name)); }
  /// The atom with symbol `s`.
  TermId atom(SymbolId s);
  /// An integer.
  TermId integer(int64_t v);
  /// A float.
  TermId floating(double v);
  /// A string ("...").
  TermId string(std::string_view text);
  /// The numbered variable `index` (template variables).
  TermId var(uint32_t index);
  /// A compound term name(args...); arity 0 gives the atom.
  TermId compound(SymbolId name, const TermId* args, uint32_t arity);
  /// Convenience overload.
  TermId compound(SymbolId name, const std::vector<TermId>& args) {
    return compound(name, args.data(), static_cast<uint32_t>(args.size()));
  }
  /// The list [items... | tail].
  TermId list(const std::vector<TermId>& items, TermId tail);
  /// The list [items...].
  TermId list(const std::vector<TermId>& items) { return list(items, nil_); }

  /// Kind of term t.
  TermTag tag(TermId t) const { return nodes_[t].tag; }
  /// True when t holds no variables.
  bool ground(TermId t) const { return nodes_[t].ground; }
  /// Atom/compound/string symbol.
  SymbolId name(TermId t) const { return nodes_[t].sym; }
  /// Compound arity (0 for everything else).
  uint32_t arity(TermId t) const { return nodes_[t].arity; }
  /// Argument i (0-based) of a compound.
  TermId arg(TermId t, uint32_t i) const { return args_[nodes_[t].args + i]; }
  /// Pointer to the arguments of a compound.
  const TermId* args(TermId t) const { return args_.data() + nodes_[t].args; }
  /// Integer value.
  int64_t intValue(TermId t) const { return nodes_[t].value; }
  /// Float value.
  double floatValue(TermId t) const;
  /// Variable index.
  uint32_t varIndex(TermId t) const { return static_cast<uint32_t>(nodes_[t].value); }
  /// 1 + the largest variable index in t (0 for ground terms).
  uint32_t varCount(TermId t) const { return nodes_[t].vars; }
  /// True for Int and Float.
  bool isNumber(TermId t) const { return tag(t) == TermTag::Int || tag(t) == TermTag::Float; }
  /// True for an atom or compound named `s` with `n` arguments.
  bool is(TermId t, SymbolId s, uint32_t n) const {
    auto k = tag(t);
    return (k == TermTag::Atom || k == TermTag::Compound) && name(t) == s && arity(t) == n;
  }
  /// True for atoms and compounds (callable terms).
  bool callable(TermId t) const { return tag(t) == TermTag::Atom || tag(t) == TermTag::Compound; }

  /// The predicate indicator "name/arity" of a callable term.
  std::string indicator(TermId t) const;
  /// The term as ProbLog prints it (operators, lists, quoted atoms; variables as X<n>).
  std::string str(TermId t) const;
  /// As str(), with the brackets an argument above priority 999 needs
  /// (f((p :- q))), so that the reader reads it back: term_to_atom/2.
  std::string readable(TermId t) const;
  /// As str(), but atoms and strings unquoted (write/1 in SWI-Prolog, format's ~w).
  std::string text(TermId t) const;
  /// The term as source text ProbLog reads back (quoted, fully bracketed operators).
  std::string source(TermId t) const;
  /// An atom name quoted when it must be.
  std::string quoteAtom(const std::string& name) const;

  /// Standard order of terms: Var < Number < Atom < String < Compound; -1/0/1.
  int compare(TermId a, TermId b) const;

  /// Renames the variables of t to 0..k-1 in order of first appearance.
  TermId normalizeVars(TermId t);
  /// Replaces variable i by subst[i] (which must be large enough).
  TermId substitute(TermId t, const std::vector<TermId>& subst);

  /// Common symbols.
  SymbolId sNil, sDot, sComma, sSemicolon, sNeck, sArrow, sSoftArrow, sNot, sNot2, sTrue, sFalse, sFail,
      sProb, sCall, sMinus, sPlus, sColon, sBar, sCurly, sQuery, sEvidence, sCut, sLeftArrow, sEq, sSlash,
      sDollarAgg, sEmpty;
  /// The atoms [] and true.
  TermId nil() const { return nil_; }
  TermId trueAtom() const { return true_; }

  /// Number of stored terms (memory diagnostics).
  size_t size() const { return nodes_.size(); }

 private:
  struct Node {
    TermTag tag;
    bool ground;
    uint32_t arity;
    SymbolId sym;
    uint32_t args;
    uint32_t vars;
    int64_t value;
  };
  struct Hash {
    const TermStore* s;
    size_t operator()(TermId t) const;
  };
  struct Eq {
    const TermStore* s;
    bool operator()(TermId a, TermId b) const;
  };
  TermId intern(Node n, const TermId* args);
  void write(std::string& out, TermId t, int maxPrec, bool quoted, bool sourceForm) const;

  std::vector<std::string> symbols_;
  std::unordered_map<std::string, SymbolId> symbolIndex_;
  std::vector<Node> nodes_;
  std::vector<TermId> args_;
  std::unordered_set<TermId, Hash, Eq> index_;
  TermId nil_ = 0, true_ = 0;
};

/// Shortest decimal text that reads back as v, with ".0" when it looks integral (Python repr).
std::string formatFloat(double v);

}  // namespace semap::logic
