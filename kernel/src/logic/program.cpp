// Program: reading ProbLog text into the clause database (directives,
// probabilistic clauses and annotated disjunctions, negative heads,
// aggregate heads), grounding on a thread with a large stack, export as
// ProbLog text, and evaluation through an inference backend.

#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <functional>
#include <optional>

#include "database.hpp"
#include "grounder.hpp"
#include "semap/logic/engine.hpp"
#include "semap/logic/reader.hpp"

namespace semap::logic {

const char* libraryText();

namespace fs = std::filesystem;

/// What identifies a consulted file: its canonical path, or the path as given
/// where there is none (a pipe such as /dev/stdin or <(...)).
static std::string sameFileKey(const fs::path& p) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal().string() : canonical.string();
}

struct Program::Impl {
  TermStore store;
  Database db;
  std::vector<TermId> source;  // user clauses and directives, for toProblog
  std::vector<std::string> consulted;
  GroundingStats stats;
  bool unknownFails = false;
  size_t anonymous = 0;
  /// DTProbLog's decisions: a ground fact (`?::umbrella.`) or a clause whose
  /// body grounds its head (`?::marketed(P) :- person(P).`), each grounding
  /// one decision; their head, where, and the annotated clause in db.ads
  struct Decision {
    TermId head;
    SourceLocation location;
    int ad = -1;
  };
  std::vector<Decision> decisions;
  std::vector<int> decisionFacts;  ///< of the last ground(): the facts decisions made
  /// ProbLog2's lfi: the learnable parameters (`t(_)::a.`), the annotated
  /// clauses that have them, each one's index in `source` and in db.ads,
  /// and where each fact of the last grounding comes from.
  std::vector<Parameter> parameters;
  std::vector<LearnableClause> learnableClauses;
  std::vector<size_t> learnableSource;
  std::vector<int> learnableOfAd;  ///< db.ads index -> learnable clause, -1 (sized to db.ads)
  std::vector<FactOrigin> origins;

  Impl() {
    DiagnosticSink sink;
    auto buf = std::make_shared<SourceBuffer>("library", libraryText());
    for (const ReadClause& rc : readProgram(store, buf, sink)) addClause(rc, sink, "", true);
    if (sink.hasErrors()) throw Error("internal: the built-in library does not read:\n" + sink.renderToString());
  }

  bool load(const std::shared_ptr<const SourceBuffer>& buf, DiagnosticSink& sink, const std::string& baseDir) {
    const size_t before = sink.errorCount();
    for (const ReadClause& rc : readProgram(store, buf, sink)) addClause(rc, sink, baseDir, false);
    return sink.errorCount() == before;
  }

  // A ground arithmetic expression's value, when it has one without the machine.
  std::optional<double> constant(TermId t) {
    switch (store.tag(t)) {
      case TermTag::Int: return static_cast<double>(store.intValue(t));
      case TermTag::Float: return store.floatValue(t);
      case TermTag::Atom: {  // the arithmetic constants of the evaluator (builtins.cpp), but random
        const std::string& f = store.symbolName(store.name(t));
        if (f == "pi") return M_PI;
        if (f == "e") return M_E;
        if (f == "inf" || f == "infinite") return INFINITY;
        if (f == "nan") return NAN;
        if (f == "epsilon") return 2.220446049250313e-16;
        if (f == "max_tagged_integer") return static_cast<double>((int64_t(1) << 60) - 1);
        return std::nullopt;
      }
      case TermTag::Compound: {
        const std::string& f = store.symbolName(store.name(t));
        if (store.arity(t) == 1 && f == "-") {
          auto x = constant(store.arg(t, 0));
          if (x) return -*x;
          return std::nullopt;
        }
        if (store.arity(t) != 2) return std::nullopt;
        auto x = constant(store.arg(t, 0)), y = constant(store.arg(t, 1));
        if (!x || !y) return std::nullopt;
        if (f == "+") return *x + *y;
        if (f == "-") return *x - *y;
        if (f == "*") return *x * *y;
        if (f == "/") return *y == 0 ? std::nullopt : std::optional<double>(*x / *y);
        if (f == "**" || f == "^") return std::pow(*x, *y);
        return std::nullopt;
      }
      default: return std::nullopt;
    }
  }

  Predicate& predicateOf(TermId head, bool library) {
    auto& map = library ? db.libPredicates : db.predicates;
    auto key = predicateKey(store.name(head), store.arity(head));
    auto it = map.find(key);
    if (it == map.end()) {
      Predicate p;
      p.name = store.name(head);
      p.arity = store.arity(head);
      p.library = library;
      it = map.emplace(key, std::move(p)).first;
    }
    return it->second;
  }

  // Checks a head; reports and returns false when it cannot be defined.
  bool checkHead(TermId head, const SourceLocation& loc, DiagnosticSink& sink, bool library) {
    if (!store.callable(head)) {
      sink.error(loc, "unexpected fact '" + store.str(head) + "': a clause head must be an atom or compound term (GroundingError)");
      return false;
    }
    const std::string& n = store.symbolName(store.name(head));
    const uint32_t a = store.arity(head);
    if ((a == 2 && (n == "," || n == ";" || n == "->" || n == ":-" || n == "<-")) ||
        (a == 1 && (n == "\\+" || n == "not"))) {
      sink.error(loc, "unexpected fact '" + store.str(head) + "' (GroundingError)");
      return false;
    }
    if (!library && isBuiltinPredicate(n, a)) {
      sink.error(loc, "cannot overwrite built-in '" + n + "/" + std::to_string(a) + "' (AccessError)");
      return false;
    }
    return true;
  }

  // Replaces a head argument written f<X> (library(aggregate)) by a variable
  // and wraps the body in '$aggregate'.
  void aggregateHead(TermId& head, TermId& body, uint32_t& nvars) {
    auto rewrite = [&](TermId h, TermId& out) -> bool {
      if (store.tag(h) != TermTag::Compound) return false;
      std::vector<TermId> args(store.args(h), store.args(h) + store.arity(h));
      int at = -1;
      for (size_t i = 0; i < args.size(); ++i)
        if (store.is(args[i], store.sDollarAgg, 2)) at = static_cast<int>(i);
      if (at < 0) return false;
      TermId agg = args[static_cast<size_t>(at)];
      TermId r = store.var(nvars++);
      std::vector<TermId> group;
      for (size_t i = 0; i < args.size(); ++i)
        if (static_cast<int>(i) != at) group.push_back(args[i]);
      args[static_cast<size_t>(at)] = r;
      out = store.compound(store.name(h), args);
      TermId g = store.compound(store.symbol("$group"), group);
      std::vector<TermId> a = {store.arg(agg, 0), store.arg(agg, 1), g, body, r};
      body = store.compound(store.symbol("$aggregate"), a);
      return true;
    };
    TermId out;
    if (rewrite(head, out)) {
      head = out;
      return;
    }
    if (store.is(head, store.sColon, 2)) {
      TermId inner = store.arg(head, 1);
      if (rewrite(inner, out)) {
        TermId a[2] = {store.arg(head, 0), out};
        head = store.compound(store.sColon, a, 2);
      }
    }
  }

  void directive(TermId d, const ReadClause& rc, DiagnosticSink& sink, const std::string& baseDir, bool library) {
    const std::string n = store.callable(d) ? store.symbolName(store.name(d)) : "";
    const uint32_t a = store.callable(d) ? store.arity(d) : 0;
    if ((n == "consult" || n == "include" || n == "ensure_loaded") && a == 1) {
      TermId f = store.arg(d, 0);
      std::vector<TermId> files;
      if (store.is(f, store.sDot, 2)) {
        for (TermId x = f; store.is(x, store.sDot, 2); x = store.arg(x, 1)) files.push_back(store.arg(x, 0));
      } else {
        files.push_back(f);
      }
      for (TermId x : files) consult(x, rc.location, sink, baseDir);
      return;
    }
    if (store.is(d, store.sDot, 2)) {
      for (TermId x = d; store.is(x, store.sDot, 2); x = store.arg(x, 1)) consult(store.arg(x, 0), rc.location, sink, baseDir);
      return;
    }
    if (!library) source.push_back(rc.term);
    if (n == "use_module" && (a == 1 || a == 2)) {
      TermId m = store.arg(d, 0);
      if (store.is(m, store.symbol("library"), 1)) {
        static const std::vector<std::string> known = {"lists", "apply", "aggregate", "collect", "cut",
                                                       "scope", "string", "assert", "control", "builtin"};
        std::string lib = store.callable(store.arg(m, 0)) ? store.symbolName(store.name(store.arg(m, 0))) : "";
        bool ok = false;
        for (const auto& k : known) ok = ok || k == lib;
        if (!ok) sink.warning(rc.location, "library(" + lib + ") is not available; its predicates are unknown");
        return;
      }
      consult(m, rc.location, sink, baseDir);
      return;
    }
    if (n == "unknown" && a == 1) {
      unknownFails = store.str(store.arg(d, 0)) == "fail";
      return;
    }
    // declarations that change nothing here are accepted silently; what
    // would change the program's meaning is said (audit K: a silent
    // set_prolog_flag(double_quotes, codes) changed what "ab" means)
    static const std::vector<std::string> harmless = {"dynamic", "discontiguous", "style_check", "module"};
    for (const auto& k : harmless)
      if (k == n) return;
    if (n == "initialization") {
      sink.warning(rc.location, "the directive '" + store.str(d) + "' is ignored: initialization goals are not run");
      return;
    }
    if (n == "set_prolog_flag") {
      sink.warning(rc.location, "the directive '" + store.str(d) +
                                    "' is ignored: Prolog flags cannot be set (a double-quoted text stays a string)");
      return;
    }
    sink.warning(rc.location, "the directive '" + store.str(d) + "' is ignored");
  }

  void consult(TermId f, const SourceLocation& loc, DiagnosticSink& sink, const std::string& baseDir) {
    std::string name = store.tag(f) == TermTag::Atom || store.tag(f) == TermTag::String
                           ? store.symbolName(store.name(f))
                           : store.str(f);
    fs::path p = fs::path(name);
    if (p.is_relative() && !baseDir.empty()) p = fs::path(baseDir) / p;
    // the non-throwing forms: a name the system refuses (too long, say) is
    // an error at the directive, not an exception
    std::error_code why;
    bool found = fs::exists(p, why);
    if (!found && !why) {
      std::error_code withPl;
      if (fs::exists(fs::path(p.string() + ".pl"), withPl)) {
        p = fs::path(p.string() + ".pl");
        found = true;
      }
    }
    if (!found) {
      auto shortened = [](const std::string& t) { return t.size() > 80 ? t.substr(0, 77) + "..." : t; };
      sink.error(loc, "consult: cannot find the file '" + shortened(name) + "' (" + shortened(p.string()) + ")" +
                          (why ? ": " + why.message() : std::string()));
      return;
    }
    std::string canon = sameFileKey(p);
    for (const auto& c : consulted)
      if (c == canon) return;  // each file once: also breaks consult cycles
    consulted.push_back(canon);
    std::shared_ptr<const SourceBuffer> buf;
    try {
      buf = SourceBuffer::fromFile(p.string());
    } catch (const Error& e) {
      sink.error(loc, e.what());
      return;
    }
    load(buf, sink, p.parent_path().string());
  }

  void addClause(const ReadClause& rc, DiagnosticSink& sink, const std::string& baseDir, bool library) {
    TermId t = rc.term;
    const SourceLocation& loc = rc.location;
    if (store.is(t, store.sNeck, 1)) {
      directive(store.arg(t, 0), rc, sink, baseDir, library);
      return;
    }
    TermId head = t, body = store.trueAtom();
    if (store.is(t, store.sNeck, 2) || store.is(t, store.sLeftArrow, 2)) {
      head = store.arg(t, 0);
      body = store.arg(t, 1);
    }
    if (store.tag(head) == TermTag::Var || store.tag(body) == TermTag::Var) {
      if (store.tag(head) == TermTag::Var) {
        sink.error(loc, "a clause head is a variable (GroundingError)");
        return;
      }
    }
    uint32_t nvars = store.varCount(t);
    const auto sites = std::make_shared<const std::vector<TermSite>>(rc.sites);
    // annotated heads: p::h, p1::h1; p2::h2, \+h, p::\+h
    std::vector<TermId> alts;
    if (store.is(head, store.sSemicolon, 2) || store.is(head, store.sProb, 2)) {
      for (TermId x = head;;) {
        if (store.is(x, store.sSemicolon, 2)) {
          alts.push_back(store.arg(x, 0));
          x = store.arg(x, 1);
        } else {
          alts.push_back(x);
          break;
        }
      }
    }
    if (!alts.empty()) {
      AnnotatedDisjunction ad;
      ad.body = body;
      ad.location = loc;
      ad.sites = sites;
      // learnable heads (ProbLog2's lfi): t(_) starts where the learner
      // puts it and t(P) at P; both are grounded at a value that keeps the
      // disjunction's sum at most 1, the learner sets the real ones
      std::vector<char> learnable(alts.size(), 0);
      std::vector<double> fixed(alts.size(), 0.0);
      double claimed = 0;  // constant heads and t(P) starts
      size_t randomStarts = 0;
      bool allConstant = true;
      for (size_t i = 0; i < alts.size(); ++i) {
        if (!store.is(alts[i], store.sProb, 2)) continue;  // reported below
        const TermId p = store.arg(alts[i], 0);
        if (store.tag(p) == TermTag::Compound && store.name(p) == store.symbol("t")) {
          if (store.arity(p) != 1) {
            sink.error(loc, "'" + store.str(p) +
                                "': a learnable probability is t(_) or t(P) with a start value P (ProbLog2's lfi) "
                                "(InvalidValue)");
            return;
          }
          learnable[i] = 1;
          const TermId start = store.arg(p, 0);
          if (store.tag(start) == TermTag::Var) {
            ++randomStarts;
            continue;
          }
          const auto v = constant(start);
          if (!v || !(*v >= 0 && *v <= 1)) {
            sink.error(loc, "the start value of '" + store.str(p) + "' is not a number in [0, 1] (InvalidValue)");
            return;
          }
          claimed += *v;
        } else if (const auto v = constant(p)) {
          fixed[i] = *v;
          claimed += *v;
        } else {
          allConstant = false;
        }
      }
      const bool anyLearnable = std::find(learnable.begin(), learnable.end(), 1) != learnable.end();
      if (anyLearnable && (!allConstant || library)) {
        sink.error(loc,
                   "an annotated disjunction with learnable heads (t(...)) needs a constant probability on "
                   "each of its other heads (InvalidValue)");
        return;
      }
      const double randomStart = std::max(0.0, 1.0 - claimed) / static_cast<double>(randomStarts + 1);
      std::vector<int> headParameter(alts.size(), -1);
      std::vector<Parameter> newParameters;
      std::vector<bool> negative;
      std::optional<Decision> decision;  // a DTProbLog decision clause (?::h :- body.)
      double sum = 0;
      bool sumKnown = true;
      size_t altIndex = 0;
      for (TermId alt : alts) {
        const size_t thisAlt = altIndex++;
        if (!store.is(alt, store.sProb, 2)) {
          sink.error(loc, "unexpected fact '" + store.str(head) +
                              "': every head of an annotated disjunction needs a probability (GroundingError)");
          return;
        }
        TermId p = store.arg(alt, 0), h = store.arg(alt, 1);
        if (store.tag(p) == TermTag::Atom && store.symbolName(store.name(p)) == "?") {
          // a decision (DTProbLog): a fact whose truth the decision search
          // sets; 0.5 until then, and ground() refuses it unless asked
          if (alts.size() != 1) {
            sink.error(loc, "a decision '?::" + store.str(h) +
                                "' cannot be a head of an annotated disjunction (DTProbLog's ?::a. or "
                                "?::a(X) :- body(X).) (InvalidValue)");
            return;
          }
          if (!store.ground(h) && store.is(body, store.sTrue, 0)) {
            sink.error(loc, "a decision '?::" + store.str(h) +
                                "' has variables and no body to ground them: each grounding of a decision is "
                                "one choice, so write ?::" +
                                store.str(h) + " :- Body. with a body that binds them (InvalidValue)");
            return;
          }
          decision = Decision{h, loc, -1};  // recorded with its clause below
          p = store.floating(0.5);
        }
        if (learnable[thisAlt]) {
          Parameter param;
          std::vector<TermId> named(nvars);
          for (uint32_t k = 0; k < nvars; ++k) named[k] = store.atom(k < rc.variables.size() ? rc.variables[k] : "_");
          param.annotation = store.text(store.substitute(alt, named));
          const TermId start = store.arg(p, 0);
          if (store.tag(start) != TermTag::Var) param.initial = *constant(start);
          param.clause = static_cast<int>(learnableClauses.size());
          param.head = static_cast<int>(thisAlt);
          param.location = loc;
          headParameter[thisAlt] = static_cast<int>(parameters.size() + newParameters.size());
          newParameters.push_back(std::move(param));
          p = store.floating(newParameters.back().initial.value_or(randomStart));
        }
        bool neg = false;
        if (store.is(h, store.sNot, 1)) {
          neg = true;
          h = store.arg(h, 0);
        }
        if (!checkHead(h, loc, sink, library)) return;
        auto v = constant(p);
        if (v) {
          if (!(*v >= 0 && *v <= 1 + 1e-12)) {  // NaN too
            sink.error(loc, "the probability " + formatFloat(*v) + " of '" + store.str(h) +
                                "' is not " + (std::isfinite(*v) ? "in [0, 1]" : "a finite number in [0, 1]") +
                                " (InvalidValue)");
            return;
          }
          sum += *v;
        } else if ((store.tag(p) != TermTag::Var && !store.callable(p)) ||
                   (store.tag(p) == TermTag::Atom && store.symbolName(store.name(p)) != "random")) {
          // a string, or an atom that is no arithmetic constant (foo::a.)
          sink.error(loc, "'" + store.str(p) + "' is not a probability (InvalidValue)");
          return;
        } else {
          sumKnown = false;
        }
        ad.heads.push_back(h);
        ad.probabilities.push_back(p);
        negative.push_back(neg);
      }
      if (sumKnown && sum > 1 + 1e-9) {
        sink.error(loc, "the probabilities of the annotated disjunction sum to " + formatFloat(sum) +
                            ", more than 1 (InvalidValue)");
        return;
      }
      ad.nvars = nvars;
      ad.keyVars = keyVariables(ad);
      if (decision && !bindsOnlyTheHead(ad)) {
        // one grounding of the clause per choice: a body variable outside the head would make a
        // decision of several choices
        sink.error(loc, "the body of the decision '?::" + store.str(ad.heads.front()) +
                            "' has variables that its head does not: every variable must be in the head, "
                            "so that each grounding of the head is one decision (InvalidValue)");
        return;
      }
      const int adIndex = static_cast<int>(db.ads.size());
      db.ads.push_back(ad);
      if (decision) {
        decision->ad = adIndex;
        decisions.push_back(*decision);
      }
      learnableOfAd.resize(db.ads.size(), -1);
      if (anyLearnable) {
        learnableOfAd[static_cast<size_t>(adIndex)] = static_cast<int>(learnableClauses.size());
        learnableClauses.push_back(LearnableClause{headParameter, fixed, loc});
        learnableSource.push_back(source.size());  // the clause is pushed below (never a library one)
        for (Parameter& param : newParameters) parameters.push_back(std::move(param));
      }
      for (size_t i = 0; i < ad.heads.size(); ++i) {
        Clause c;
        c.head = ad.heads[i];
        c.body = body;
        c.nvars = nvars;
        c.ad = adIndex;
        c.headIndex = static_cast<int>(i);
        c.negative = negative[i];
        c.library = library;
        c.location = loc;
        c.sites = sites;
        push(c, library);
      }
      if (!library) source.push_back(t);
      return;
    }
    bool neg = false;
    if (store.is(head, store.sNot, 1)) {
      neg = true;
      head = store.arg(head, 0);
    }
    if (!checkHead(head, loc, sink, library)) return;
    aggregateHead(head, body, nvars);
    Clause c;
    c.head = head;
    c.body = body;
    c.nvars = nvars;
    c.negative = neg;
    c.library = library;
    c.location = loc;
    c.sites = sites;
    push(c, library);
    if (!library) source.push_back(t);
  }

  // Sets in[i] for every variable i of t.
  void markVariables(TermId t, std::vector<char>& in) const {
    if (store.ground(t)) return;
    if (store.tag(t) == TermTag::Var) {
      in[store.varIndex(t)] = 1;
      return;
    }
    for (uint32_t i = 0; i < store.arity(t); ++i) markVariables(store.arg(t, i), in);
  }

  // Every key variable of `ad` (see keyVariables) occurs in its first head.
  bool bindsOnlyTheHead(const AnnotatedDisjunction& ad) const {
    std::vector<char> inHead(ad.nvars, 0);
    markVariables(ad.heads.front(), inHead);
    for (uint32_t v : ad.keyVars)
      if (!inHead[v]) return false;
    return true;
  }

  // Variables of the heads, the probabilities and the body outside of
  // meta calls (findall/3, \+, forall/2, ...), whose bindings are local.
  std::vector<uint32_t> keyVariables(const AnnotatedDisjunction& ad) {
    std::vector<char> in(ad.nvars, 0);
    auto mark = [&](TermId t) { markVariables(t, in); };
    std::function<void(TermId)> body = [&](TermId g) {
      if (store.ground(g)) return;
      if (store.tag(g) != TermTag::Compound) {
        mark(g);
        return;
      }
      const std::string& n = store.symbolName(store.name(g));
      const uint32_t a = store.arity(g);
      if ((n == "," || n == ";" || n == "->" || n == "*->") && a == 2) {
        body(store.arg(g, 0));
        body(store.arg(g, 1));
        return;
      }
      if (((n == "\\+" || n == "not") && a == 1) || (n == "forall" && a == 2)) return;
      if ((n == "findall" || n == "all" || n == "all_or_none" || n == "aggregate_all") && (a == 3 || a == 4)) {
        for (uint32_t i = 2; i < a; ++i) mark(store.arg(g, i));
        return;
      }
      mark(g);
    };
    for (TermId h : ad.heads) mark(h);
    for (TermId p : ad.probabilities) mark(p);
    body(ad.body);
    std::vector<uint32_t> out;
    for (uint32_t k = 0; k < ad.nvars; ++k)
      if (in[k]) out.push_back(k);
    return out;
  }

  void push(const Clause& c, bool library) {
    Predicate& p = predicateOf(c.head, library);
    auto idx = static_cast<uint32_t>(db.clauses.size());
    db.clauses.push_back(c);
    if (c.negative) p.negClauses.push_back(idx);
    else p.clauses.push_back(idx);
    if (c.body != store.trueAtom() || c.negative) p.factsOnly = false;
    p.indexed = false;
    p.byFirst.clear();
    p.varFirst.clear();
  }
};

Program::Program() : impl_(std::make_unique<Impl>()) {}
Program::~Program() = default;
Program::Program(Program&&) noexcept = default;
Program& Program::operator=(Program&&) noexcept = default;

bool Program::loadFile(const std::string& path, DiagnosticSink& sink) {
  std::shared_ptr<const SourceBuffer> buf;
  try {
    buf = SourceBuffer::fromFile(path);
  } catch (const InputError& e) {
    sink.error(SourceLocation{path, 0, 0, 1}, e.what());
    return false;
  }
  impl_->consulted.push_back(sameFileKey(path));
  return impl_->load(buf, sink, fs::path(path).parent_path().string());
}

bool Program::loadString(const std::string& text, DiagnosticSink& sink, const std::string& name) {
  auto buf = std::make_shared<SourceBuffer>(name, text);
  std::string base = name.empty() || name[0] == '<' ? std::string() : fs::path(name).parent_path().string();
  return impl_->load(buf, sink, base);
}

void Program::addClause(const std::string& clauseText) {
  DiagnosticSink sink;
  std::string name = "<clause " + std::to_string(++impl_->anonymous) + ">";
  loadString(clauseText, sink, name);
  sink.throwIfErrors();
}

void Program::addFact(const std::string& atom, double probability) {
  if (!(probability >= 0 && probability <= 1))
    throw InputError("addFact: the probability " + formatFloat(probability) + " of '" + atom + "' is not in [0, 1]");
  addClause(formatFloat(probability) + "::(" + atom + ").");
}

void Program::addQuery(const std::string& atom) { addClause("query((" + atom + "))."); }

void Program::addEvidence(const std::string& atom, bool value) {
  addClause("evidence((" + atom + ")," + (value ? "true" : "false") + ").");
}

namespace {

struct GroundJob {
  Program::Impl* impl;
  GroundingOptions options;
  GroundProgram result;
  std::vector<std::pair<int, int>> origins;
  std::exception_ptr error;
};

void* groundThread(void* arg) {
  auto* job = static_cast<GroundJob*>(arg);
  try {
    Grounder g(job->impl->store, job->impl->db, job->options);
    job->result = g.run(job->impl->stats);
    job->origins = g.factOrigins();
  } catch (...) {
    job->error = std::current_exception();
  }
  return nullptr;
}

}  // namespace

GroundProgram Program::ground(const GroundingOptions& options) {
  if (!options.decisions && !impl_->decisions.empty()) {
    DiagnosticSink sink;
    const SourceLocation& at = impl_->decisions.front().location;
    sink.addSourceIfReadable(at.file);
    sink.error(at, "'?::" + impl_->store.str(impl_->decisions.front().head) +
                       "' is a decision (DTProbLog): its truth is chosen, it has no probability; "
                       "semap prob --dt finds the decisions of highest expected utility (InvalidValue)");
    throw LogicError("InvalidValue", sink.renderMessage());
  }
  if (!options.learning && !impl_->parameters.empty()) {
    DiagnosticSink sink;
    const Parameter& first = impl_->parameters.front();
    sink.addSourceIfReadable(first.location.file);
    sink.error(first.location, "'" + first.annotation +
                                   "' is a learnable probability (ProbLog2's lfi): it has no value to infer with; "
                                   "semap prob --lfi EXAMPLES learns it from examples (InvalidValue)");
    throw LogicError("InvalidValue", sink.renderMessage());
  }
  auto start = std::chrono::steady_clock::now();
  GroundJob job{impl_.get(), options, {}, {}, nullptr};
  if (impl_->unknownFails) job.options.unknownFails = true;
  impl_->stats = GroundingStats{};
  // Resolution recurses once per nested call: run it on a thread with a
  // large (lazily committed) stack so deep recursion cannot overflow.
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, size_t(1) << 29);
  pthread_t thread;
  if (pthread_create(&thread, &attr, groundThread, &job) != 0) {
    pthread_attr_destroy(&attr);
    groundThread(&job);
  } else {
    pthread_attr_destroy(&attr);
    pthread_join(thread, nullptr);
  }
  if (job.error) std::rethrow_exception(job.error);
  impl_->origins.assign(job.origins.size(), FactOrigin{});
  // the decisions' facts, in the order the decisions were read, each one's groundings as made
  impl_->decisionFacts.clear();
  if (!impl_->decisions.empty()) {
    std::vector<int> order(impl_->db.ads.size(), -1);
    for (size_t d = 0; d < impl_->decisions.size(); ++d)
      order[static_cast<size_t>(impl_->decisions[d].ad)] = static_cast<int>(d);
    std::vector<std::pair<int, int>> found;  // (decision, fact)
    for (size_t f = 0; f < job.origins.size(); ++f) {
      const int ad = job.origins[f].first;
      if (ad >= 0 && static_cast<size_t>(ad) < order.size() && order[static_cast<size_t>(ad)] >= 0)
        found.emplace_back(order[static_cast<size_t>(ad)], static_cast<int>(f));
    }
    std::sort(found.begin(), found.end());
    for (const auto& [d, f] : found) impl_->decisionFacts.push_back(f);
  }
  for (size_t f = 0; f < job.origins.size(); ++f) {
    const int ad = job.origins[f].first;
    if (ad < 0 || static_cast<size_t>(ad) >= impl_->learnableOfAd.size()) continue;
    const int clause = impl_->learnableOfAd[static_cast<size_t>(ad)];
    if (clause >= 0) impl_->origins[f] = FactOrigin{clause, job.origins[f].second};
  }
  impl_->stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::move(job.result);
}

const GroundingStats& Program::stats() const { return impl_->stats; }

std::string Program::toProblog() const {
  std::string out;
  for (TermId t : impl_->source) out += impl_->store.source(t) + ".\n";
  return out;
}

size_t Program::clauseCount() const { return impl_->source.size(); }

InferenceResult evaluate(const GroundProgram& program, InferenceBackend& backend) {
  backend.prepare(program);
  return backend.marginals({}, true);
}

std::optional<SourceLocation> Program::definition(const std::string& name, unsigned arity) const {
  const SymbolId symbol = impl_->store.symbol(name);
  const auto it = impl_->db.predicates.find(predicateKey(symbol, arity));
  if (it == impl_->db.predicates.end()) return std::nullopt;
  const Predicate& p = it->second;
  std::optional<SourceLocation> first;
  for (const auto* list : {&p.clauses, &p.negClauses})
    for (uint32_t c : *list) {
      const SourceLocation& at = impl_->db.clauses[c].location;
      if (!first || std::make_pair(at.line, at.column) < std::make_pair(first->line, first->column)) first = at;
    }
  return first;
}

std::vector<Program::Parameter> Program::learnableParameters() const { return impl_->parameters; }

std::vector<Program::LearnableClause> Program::learnableClauses() const { return impl_->learnableClauses; }

const std::vector<Program::FactOrigin>& Program::factOrigins() const { return impl_->origins; }

std::string Program::toProblog(const std::vector<double>& values, size_t clauses) const {
  if (values.size() != impl_->parameters.size())
    throw Error("toProblog: " + std::to_string(values.size()) + " values for " +
                std::to_string(impl_->parameters.size()) + " learnable parameters");
  TermStore& st = impl_->store;
  std::vector<int> clauseAt(impl_->source.size(), -1);  // source index -> learnable clause
  for (size_t c = 0; c < impl_->learnableSource.size(); ++c) clauseAt[impl_->learnableSource[c]] = static_cast<int>(c);
  std::string out;
  for (size_t i = 0; i < std::min(clauses, impl_->source.size()); ++i) {
    TermId t = impl_->source[i];
    if (clauseAt[i] >= 0) {
      const LearnableClause& lc = impl_->learnableClauses[static_cast<size_t>(clauseAt[i])];
      size_t head = 0;
      // the heads left to right, as the reader split them
      std::function<TermId(TermId)> rewrite = [&](TermId h) -> TermId {
        if (st.is(h, st.sSemicolon, 2)) {
          const TermId left = rewrite(st.arg(h, 0));
          return st.compound(st.sSemicolon, {left, rewrite(st.arg(h, 1))});
        }
        const int param = head < lc.parameters.size() ? lc.parameters[head] : -1;
        ++head;
        if (param < 0 || !st.is(h, st.sProb, 2)) return h;
        return st.compound(st.sProb, {st.floating(values[static_cast<size_t>(param)]), st.arg(h, 1)});
      };
      t = st.is(t, st.sNeck, 2) ? st.compound(st.sNeck, {rewrite(st.arg(t, 0)), st.arg(t, 1)}) : rewrite(t);
    }
    out += st.source(t) + ".\n";
  }
  return out;
}

std::vector<std::string> Program::decisions() const {
  std::vector<std::string> out;
  for (const auto& d : impl_->decisions) out.push_back(impl_->store.str(d.head));
  return out;
}

std::vector<std::string> Program::decisionGoals() const {
  std::vector<std::string> out;
  for (const auto& d : impl_->decisions) out.push_back(impl_->store.source(d.head));
  return out;
}

const std::vector<int>& Program::decisionFacts() const { return impl_->decisionFacts; }

namespace {
// utility(A, V) :- Body, or a utility with variables: its answers need a grounding
bool isUtilityRule(const TermStore& st, const Clause& clause) {
  return !st.is(clause.body, st.sTrue, 0) || !st.ground(clause.head);
}
}  // namespace

std::vector<SourceLocation> Program::utilityRules() const {
  std::vector<SourceLocation> out;
  const auto it = impl_->db.predicates.find(predicateKey(impl_->store.symbol("utility"), 2));
  if (it == impl_->db.predicates.end()) return out;
  for (uint32_t c : it->second.clauses) {
    const Clause& clause = impl_->db.clauses[c];
    if (!clause.library && isUtilityRule(impl_->store, clause)) out.push_back(clause.location);
  }
  return out;
}

std::vector<Program::Utility> Program::utilities() const {
  std::vector<Utility> out;
  const TermStore& st = impl_->store;
  const auto it = impl_->db.predicates.find(predicateKey(impl_->store.symbol("utility"), 2));
  if (it == impl_->db.predicates.end()) return out;
  for (uint32_t c : it->second.clauses) {
    const Clause& clause = impl_->db.clauses[c];
    if (clause.library) continue;
    if (isUtilityRule(st, clause)) continue;  // its answers come from a grounding (utilityRules())
    const TermId atom = st.arg(clause.head, 0), value = st.arg(clause.head, 1);
    const bool numeric = st.tag(value) == TermTag::Int || st.tag(value) == TermTag::Float;
    if (!st.callable(atom) || !numeric)
      throw LogicError("InvalidValue", clause.location.str() +
                                           ": error: a utility must be utility(Atom, Number), not '" +
                                           st.str(clause.head) + "' (InvalidValue)");
    out.push_back(
        Utility{st.str(atom), st.source(atom),
                st.tag(value) == TermTag::Int ? static_cast<double>(st.intValue(value)) : st.floatValue(value),
                clause.location});
  }
  return out;
}

std::vector<Program::Mention> Program::mentions() const {
  std::vector<std::pair<uint32_t, Mention>> found;  // (clause index, mention): read order
  const TermStore& st = impl_->store;
  for (const auto& [directive, arity] :
       {std::pair<const char*, unsigned>{"query", 1}, {"evidence", 1}, {"evidence", 2}}) {
    const auto it = impl_->db.predicates.find(predicateKey(impl_->store.symbol(directive), arity));
    if (it == impl_->db.predicates.end()) continue;
    for (uint32_t c : it->second.clauses) {
      const Clause& clause = impl_->db.clauses[c];
      if (clause.library || st.tag(clause.head) != TermTag::Compound) continue;
      const TermId atom = st.arg(clause.head, 0);
      if (!st.callable(atom)) continue;
      found.push_back({c, {directive, st.symbolName(st.name(atom)), st.arity(atom), clause.location}});
    }
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Mention> out;
  for (auto& [index, m] : found) out.push_back(std::move(m));
  return out;
}

InferenceResult evaluate(Program& program, InferenceBackend& backend, const GroundingOptions& options) {
  GroundProgram gp = program.ground(options);
  return evaluate(gp, backend);
}

}  // namespace semap::logic
