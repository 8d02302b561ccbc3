#pragma once
/// @file The ProbLog engine: a program (clause database) read from ProbLog
/// text or built programmatically, grounded for its queries and evidence into
/// a GroundProgram, and evaluated by an InferenceBackend plugin.
///
/// Typical use (the world compiler, the coordinator, `semap prob`):
///
///     semap::logic::Program program;
///     semap::DiagnosticSink sink;
///     if (!program.loadFile("house.pl", sink)) { sink.render(std::cerr); ... }
///     program.addFact("at(cup,kitchen_table)", 0.3);      // 0.3::at(cup,kitchen_table).
///     program.addClause("found(X) :- at(X,P), seen(P).");  // any ProbLog clause
///     program.addQuery("found(cup)");
///     program.addEvidence("seen(kitchen_table)", true);
///     semap::logic::GroundProgram gp = program.ground();  // throws semap::logic::LogicError
///     auto backend = semap::loadInferenceBackend("exact");
///     semap::InferenceResult r = semap::logic::evaluate(gp, *backend);
///     for (auto& m : r.marginals) std::cout << m.query << ":\t" << m.probability << "\n";
///
/// Facts of the ground program are named by their ground atom (e.g.
/// "at(cup,kitchen_table)"), so a caller can find a fact's index and change
/// its probability with InferenceBackend::setProbabilities without grounding
/// again. Program::toProblog() writes the whole program as ProbLog2 text.
///
/// Semantics are ProbLog2's: the distribution semantics with least models;
/// annotated disjunctions become choice groups; negation is negation as
/// failure on the ground program; positive cycles keep the least-model
/// meaning (the GroundProgram is acyclic); negative cycles are errors.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/logic/ground_program.hpp"
#include "semap/plugin/inference.hpp"

namespace semap::logic {

/// An error of a ProbLog program found while grounding, carrying ProbLog2's
/// error class (UnknownClause, NonGroundProbabilisticClause, NegativeCycle,
/// NonGroundQuery, CallModeError, IndirectCallCycleError, InvalidValue,
/// InstantiationError, TypeError, GroundingError, ...). The message names the
/// file:line:col of the clause involved where there is one.
class LogicError : public InputError {
 public:
  /// `kind` is ProbLog2's class name; `message` is the full rendered text.
  LogicError(std::string kind, const std::string& message) : InputError(message), kind_(std::move(kind)) {}
  /// ProbLog2's error class name.
  const std::string& kind() const noexcept { return kind_; }

 private:
  std::string kind_;
};

/// Options of grounding.
struct GroundingOptions {
  /// Calls to undefined predicates fail instead of raising UnknownClause
  /// (what the directive `:- unknown(fail).` sets).
  bool unknownFails = false;
  /// findall/3 and aggregates over more probabilistic solutions than this are refused
  /// (they create 2^n alternative lists, as in ProbLog2).
  size_t maxFindallChoices = 20;
  /// Deepest nesting of calls before CallStackError (guards unbounded recursion).
  size_t maxDepth = 100000;
  /// Most answers (distinct derived atoms over all tables) one grounding may
  /// create before GroundingError: a program with infinitely many, such as
  /// `nat(s(X)) :- nat(X).` queried as `nat(X)`, is stopped with a message
  /// instead of running until memory is gone (100-300 bytes an answer).
  size_t maxAnswers = 2000000;
  /// Decision facts (`?::a.`, DTProbLog) are grounded as facts of
  /// probability 0.5 for the decision search to set; without this they are
  /// an error, since they have no probability.
  bool decisions = false;
  /// Learnable parameters (`t(_)::a.`, ProbLog2's lfi) are grounded as facts
  /// of their start value for the learner to set (Program::factParameters()
  /// says which facts they are); without this they are an error, since they
  /// have no probability to infer with.
  bool learning = false;
};

/// Statistics of the last grounding.
struct GroundingStats {
  size_t tables = 0;        ///< tabled calls
  size_t answers = 0;       ///< answers over all tables
  size_t derivations = 0;   ///< distinct (atom, body) pairs
  size_t cyclicComponents = 0;  ///< positive cycles broken
  double seconds = 0;       ///< wall time of ground()
};

/// A ProbLog program: clauses, probabilistic facts and clauses, annotated
/// disjunctions, queries and evidence. Not thread-safe; copyable only by
/// re-reading (use toProblog()).
class Program {
 public:
  Program();
  ~Program();
  Program(Program&&) noexcept;
  Program& operator=(Program&&) noexcept;

  /// Reads a ProbLog file (consult/1 paths are relative to it). Returns false
  /// when errors were reported to `sink` (all of them, with file:line:col).
  bool loadFile(const std::string& path, DiagnosticSink& sink);
  /// Reads ProbLog text; `name` is used in diagnostics and as the base for consult/1.
  bool loadString(const std::string& text, DiagnosticSink& sink, const std::string& name = "<string>");
  /// Adds one clause (or directive) written in ProbLog; throws InputError on bad text.
  void addClause(const std::string& clauseText);
  /// Adds `probability::atom.`; throws InputError on a bad atom or probability.
  void addFact(const std::string& atom, double probability);
  /// Adds `query(atom).` (the atom may have variables: one query per answer).
  void addQuery(const std::string& atom);
  /// Adds `evidence(atom, value).`
  void addEvidence(const std::string& atom, bool value);

  /// Grounds the part of the program relevant to its queries and evidence.
  /// Throws LogicError (ProbLog2's error classes) on an erroneous program.
  GroundProgram ground(const GroundingOptions& options = {});
  /// Statistics of the last ground().
  const GroundingStats& stats() const;

  /// The program as ProbLog2 text: every clause read or added, in order.
  std::string toProblog() const;
  /// Number of clauses (facts, rules, directives) held.
  size_t clauseCount() const;
  /// Where the first clause read or added for `name`/`arity` is (the
  /// built-in library's not counted); nothing when no clause defines it.
  std::optional<SourceLocation> definition(const std::string& name, unsigned arity) const;

  /// An atom named by a `query/1` or `evidence/1,2` clause: its predicate and
  /// where the clause is written.
  struct Mention {
    std::string directive;  ///< "query" or "evidence"
    std::string name;       ///< the atom's predicate name ...
    unsigned arity = 0;     ///< ... and arity
    SourceLocation location;
  };
  /// Every atom the program's own query and evidence clauses name (not the
  /// built-in library's; a variable or a non-callable argument is left out),
  /// in the order they were read.
  std::vector<Mention> mentions() const;

  /// DTProbLog: the decision heads, ground (`?::umbrella.`) or not
  /// (`?::marketed(P) :- person(P).`, one decision per grounding), as ProbLog
  /// prints them, in the order read.
  std::vector<std::string> decisions() const;
  /// The same as ProbLog text, to add as queries (addQuery) so that every
  /// grounding of every decision is in the ground program.
  std::vector<std::string> decisionGoals() const;
  /// The facts of the last ground() that decisions made (indices into
  /// GroundProgram::facts), in the order the decisions were read; a
  /// decision's fact is named by its ground head.
  const std::vector<int>& decisionFacts() const;
  /// DTProbLog: a `utility(Atom, Value).` fact, or an answer of a utility rule.
  struct Utility {
    std::string name;    ///< the atom as a ground fact or query is named
    std::string source;  ///< the atom as ProbLog text (for addQuery)
    double value = 0;
    SourceLocation location;
  };
  /// Every utility fact of the program, in the order read; throws
  /// LogicError on one that is not `utility(Atom, Number).` Utility rules
  /// (`utility(buys(P), 5) :- person(P).`, or with variables) are not in
  /// it: their answers need a grounding (semap prob --dt grounds them).
  std::vector<Utility> utilities() const;
  /// Whether the program has utility rules.
  bool hasUtilityRules() const { return !utilityRules().empty(); }
  /// Where each utility rule of the program is, in the order read (what an
  /// error in one of their answers can point to).
  std::vector<SourceLocation> utilityRules() const;

  /// ProbLog2's lfi: a learnable probability, one per `t(...)` annotation
  /// (`t(_)::a.`, `t(0.3)::b; t(_)::c :- d.`), shared by every grounding of
  /// its clause. In the order read.
  struct Parameter {
    std::string annotation;         ///< as written, e.g. "t(_)::heads(C)"
    std::optional<double> initial;  ///< t(0.3): 0.3; t(_): none (a random start)
    int clause = 0;                 ///< its annotated clause: the parameters of one disjunction share it
    int head = 0;                   ///< its head in that clause
    SourceLocation location;
  };
  /// An annotated clause with at least one learnable head.
  struct LearnableClause {
    std::vector<int> parameters;  ///< per head: its index in learnableParameters(), or -1 ...
    std::vector<double> fixed;    ///< ... and then the head's own constant probability
    SourceLocation location;
  };
  std::vector<Parameter> learnableParameters() const;
  std::vector<LearnableClause> learnableClauses() const;
  /// Where each fact of the last ground() comes from: the learnable clause
  /// and head that made it ({-1, -1} for a fact of no learnable clause).
  struct FactOrigin {
    int clause = -1;
    int head = -1;
  };
  const std::vector<FactOrigin>& factOrigins() const;
  /// toProblog() with each learnable annotation t(...) replaced by
  /// `values[i]` (one per learnableParameters()), of the first `clauses`
  /// clauses (clauseCount() before others were added).
  std::string toProblog(const std::vector<double>& values, size_t clauses = SIZE_MAX) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Runs `backend` on `program`: prepare + marginals with the program's evidence.
InferenceResult evaluate(const GroundProgram& program, InferenceBackend& backend);
/// Grounds `program` and runs `backend` on it.
InferenceResult evaluate(Program& program, InferenceBackend& backend, const GroundingOptions& options = {});

}  // namespace semap::logic
