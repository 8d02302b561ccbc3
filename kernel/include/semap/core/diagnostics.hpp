#pragma once
/// @file Source locations and collected diagnostics, rendered the way
/// compilers do: `file:line:col: error: message`, the source line, a caret.

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "semap/core/error.hpp"

namespace semap {

/// A position in a source file; line and column count from 1. line == 0 means
/// "the whole file" (e.g. a missing file).
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  /// Span length in columns for the caret underline (1 = a single caret).
  int length = 1;

  /// "file:line:col" (or "file" when line is 0).
  std::string str() const;
};

/// A source text kept so diagnostics can quote its lines.
class SourceBuffer {
 public:
  SourceBuffer(std::string name, std::string text);
  /// Reads a file; throws InputError naming the file when it cannot be read.
  static std::shared_ptr<const SourceBuffer> fromFile(const std::string& path);
  const std::string& name() const noexcept { return name_; }
  const std::string& text() const noexcept { return text_; }
  /// The text of line `line` (1-based) without its newline; empty if out of range.
  std::string line(int line) const;
  /// The line and column (1-based) of byte `offset` (clamped to the text's end for the line).
  SourceLocation locationOf(size_t offset) const;

 private:
  std::string name_;
  std::string text_;
  std::vector<size_t> lineStarts_;
};

enum class Severity { Note, Warning, Error };

struct Diagnostic {
  Severity severity = Severity::Error;
  SourceLocation location;
  std::string message;
  /// Optional help, e.g. "did you mean 'kitchen_table'?".
  std::string hint;
};

/// Collects diagnostics so that every problem of an input is reported at once.
class DiagnosticSink {
 public:
  void report(Diagnostic d);
  void error(SourceLocation loc, std::string message, std::string hint = {});
  void warning(SourceLocation loc, std::string message, std::string hint = {});
  void note(SourceLocation loc, std::string message);
  /// Registers a source so its lines can be quoted when rendering.
  void addSource(std::shared_ptr<const SourceBuffer> source);
  /// Registers the file at `path` when it can be read; a name with no file
  /// behind it (a program given as text) leaves the location alone.
  void addSourceIfReadable(const std::string& path);

  bool hasErrors() const noexcept { return errorCount_ > 0; }
  size_t errorCount() const noexcept { return errorCount_; }
  const std::vector<Diagnostic>& diagnostics() const noexcept { return diagnostics_; }

  /// Errors render() shows before it stops (as a compiler's error limit): a
  /// file of garbage gives thousands, and quoting each one's line is
  /// quadratic in a long line. errorCount() still counts them all.
  static constexpr size_t kShownErrors = 50;
  /// Errors kept past which report() only counts them (a 22 MB file of
  /// garbage gave two million), so memory stays bounded.
  static constexpr size_t kKeptErrors = 10000;

  /// Writes each diagnostic as `file:line:col: error: message`, then the
  /// quoted source line and a caret, then `  hint: ...`; after kShownErrors
  /// errors, one line saying how many more there are.
  void render(std::ostream& out) const;
  std::string renderToString() const;
  /// renderToString() without its final newline: an exception's message.
  std::string renderMessage() const;
  /// Throws InputError carrying the rendered diagnostics if any error was reported.
  void throwIfErrors() const;
  /// Puts the diagnostics located in `file` in the file's order (line, then
  /// column), ahead of the others, which keep their order; a note stays
  /// with the diagnostic it follows. For a reader whose checks run in
  /// passes (the run configuration: its sections, then its values).
  void sortByLocation(const std::string& file);

 private:
  std::vector<Diagnostic> diagnostics_;
  std::vector<std::shared_ptr<const SourceBuffer>> sources_;
  size_t errorCount_ = 0;
};

/// Levenshtein distance, for "did you mean" hints.
size_t editDistance(const std::string& a, const std::string& b);
/// The candidate closest to `name` when it is close enough to be a likely typo, else "".
std::string closestMatch(const std::string& name, const std::vector<std::string>& candidates);
/// "did you mean 'x'?" or "" — the usual hint text.
std::string didYouMean(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace semap
