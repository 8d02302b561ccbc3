#pragma once
/// @file The reader of the ProbLog language: Prolog terms with the standard
/// operator table (plus `::`, `<-`, `=>`), quoted atoms, strings, numbers with
/// exponents, hex/octal/binary and 0'c numbers, lists, comments. Errors are
/// collected as diagnostics with file:line:col (1-based columns, counted in
/// characters) and the reader resumes after the next full stop.

#include <memory>
#include <string>
#include <vector>

#include "semap/core/diagnostics.hpp"
#include "semap/logic/term.hpp"

namespace semap::logic {

/// Where a subterm of a clause's body is written: hash-consed terms carry no
/// positions, so the reader lists them beside the clause, for errors that
/// point at the goal that raised them instead of the clause's first column.
struct TermSite {
  TermId term = 0;
  int line = 0, column = 0;
  bool goal = false;  ///< an operand of `,` `;` `->` `*->` `|` or the body itself: a goal, not an argument
};

/// One clause as read: a stored term whose variables are numbered 0..n-1.
struct ReadClause {
  TermId term = 0;
  SourceLocation location;              ///< where the clause starts
  std::vector<std::string> variables;   ///< names of variables 0..n-1 ("_" for anonymous)
  std::vector<TermSite> sites;          ///< the body's subterms (after `:-`; all of a directive), in source order
};

/// Reads every clause of `source` into `store`; problems go to `sink`
/// (which also receives the source, so it can quote lines).
std::vector<ReadClause> readProgram(TermStore& store, const std::shared_ptr<const SourceBuffer>& source,
                                    DiagnosticSink& sink);

/// Reads one term (without the final full stop, which is optional). Throws
/// InputError with the rendered diagnostic when the text is not one term.
TermId readTerm(TermStore& store, const std::string& text, std::vector<std::string>* variables = nullptr);

}  // namespace semap::logic
