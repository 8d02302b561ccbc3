#include "semap/core/diagnostics.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "semap/core/text.hpp"

namespace semap {

std::string SourceLocation::str() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

SourceBuffer::SourceBuffer(std::string name, std::string text) : name_(std::move(name)), text_(std::move(text)) {
  lineStarts_.push_back(0);
  // a line ends at LF, CR LF, or a lone CR (old Mac text)
  for (size_t i = 0; i < text_.size(); ++i)
    if (text_[i] == '\n' || (text_[i] == '\r' && (i + 1 == text_.size() || text_[i + 1] != '\n')))
      lineStarts_.push_back(i + 1);
}

std::shared_ptr<const SourceBuffer> SourceBuffer::fromFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a folder, not a file");
  // read in chunks up to a limit: /dev/zero or a wrong, huge file must not eat the memory
  constexpr size_t kMaxBytes = size_t{1} << 30;
  if (std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) > kMaxBytes && !ec)
    throw InputError(path + ": more than 1 GiB, too large for a source file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::string text;
  std::vector<char> chunk(size_t{1} << 20);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    text.append(chunk.data(), static_cast<size_t>(in.gcount()));
    if (text.size() > kMaxBytes) throw InputError(path + ": more than 1 GiB, too large for a source file");
  }
  if (in.bad()) throw InputError(path + ": read error");
  return std::make_shared<SourceBuffer>(path, std::move(text));
}

std::string SourceBuffer::line(int line) const {
  if (line < 1 || static_cast<size_t>(line) > lineStarts_.size()) return {};
  size_t begin = lineStarts_[line - 1];
  size_t end = text_.find_first_of("\r\n", begin);
  if (end == std::string::npos) end = text_.size();
  return text_.substr(begin, end - begin);
}

SourceLocation SourceBuffer::locationOf(size_t offset) const {
  const size_t clamped = std::min(offset, text_.size());
  const auto after = std::upper_bound(lineStarts_.begin(), lineStarts_.end(), clamped);
  const size_t lineStart = *(after - 1);
  return {name_, static_cast<int>(after - lineStarts_.begin()), static_cast<int>(offset - lineStart) + 1, 1};
}

void DiagnosticSink::report(Diagnostic d) {
  if (d.severity == Severity::Error && ++errorCount_ > kKeptErrors) return;
  diagnostics_.push_back(std::move(d));
}
void DiagnosticSink::error(SourceLocation loc, std::string message, std::string hint) {
  report({Severity::Error, std::move(loc), std::move(message), std::move(hint)});
}
void DiagnosticSink::warning(SourceLocation loc, std::string message, std::string hint) {
  report({Severity::Warning, std::move(loc), std::move(message), std::move(hint)});
}
void DiagnosticSink::note(SourceLocation loc, std::string message) {
  report({Severity::Note, std::move(loc), std::move(message), {}});
}
void DiagnosticSink::sortByLocation(const std::string& file) {
  // groups: a diagnostic and the notes after it
  std::vector<std::pair<size_t, size_t>> groups;  // [begin, end)
  for (size_t i = 0; i < diagnostics_.size(); ++i)
    if (groups.empty() || diagnostics_[i].severity != Severity::Note)
      groups.emplace_back(i, i + 1);
    else
      groups.back().second = i + 1;
  auto key = [&](const std::pair<size_t, size_t>& g) {
    const SourceLocation& l = diagnostics_[g.first].location;
    return l.file == file ? std::make_tuple(0, l.line, l.column) : std::make_tuple(1, 0, 0);
  };
  std::stable_sort(groups.begin(), groups.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
  std::vector<Diagnostic> sorted;
  sorted.reserve(diagnostics_.size());
  for (const auto& [begin, end] : groups)
    for (size_t i = begin; i < end; ++i) sorted.push_back(std::move(diagnostics_[i]));
  diagnostics_ = std::move(sorted);
}

void DiagnosticSink::addSource(std::shared_ptr<const SourceBuffer> source) {
  if (source) sources_.push_back(std::move(source));
}

static const char* severityName(Severity s) {
  switch (s) {
    case Severity::Note: return "note";
    case Severity::Warning: return "warning";
    case Severity::Error: return "error";
  }
  return "error";
}

namespace {

/// Control characters (but newline and tab) and bytes that are not UTF-8 as
/// \xNN: an ESC from a file would otherwise recolour the terminal, a NUL cut
/// the message, binary garbage print raw.
std::string visible(const std::string& text) { return visibleText(text, true); }

}  // namespace

void DiagnosticSink::render(std::ostream& out) const {
  size_t shown = 0;
  for (const auto& d : diagnostics_) {
    if (d.severity == Severity::Error && shown == kShownErrors) {
      const size_t more = errorCount_ - shown;
      out << "... and " << more << " more " << (more == 1 ? "error" : "errors") << " (the first " << kShownErrors
          << " are shown)\n";
      break;
    }
    if (d.severity == Severity::Error) ++shown;
    out << visible(d.location.str()) << (d.location.file.empty() ? "" : ": ") << severityName(d.severity) << ": "
        << visible(d.message) << "\n";
    if (d.location.line > 0) {
      auto it = std::find_if(sources_.begin(), sources_.end(),
                             [&](const auto& s) { return s->name() == d.location.file; });
      if (it != sources_.end()) {
        std::string text = (*it)->line(d.location.line);
        int col = std::max(1, d.location.column);
        int length = d.location.length;
        // a very long line is shown as a window around the column
        constexpr size_t kWidth = 120, kBefore = 60;
        if (text.size() > kWidth + 40) {
          auto continuation = [&](size_t i) { return i < text.size() && (text[i] & 0xC0) == 0x80; };
          size_t begin = static_cast<size_t>(col - 1) > kBefore ? static_cast<size_t>(col - 1) - kBefore : 0;
          // a column past the line's end (an error at its end) shows the line's last window
          begin = std::min(begin, text.size() > kWidth ? text.size() - kWidth : 0);
          while (begin > 0 && continuation(begin)) --begin;
          size_t end = std::min(text.size(), begin + kWidth);
          while (continuation(end)) ++end;
          const std::string head = begin > 0 ? "..." : "";
          text = head + text.substr(begin, end - begin) + (end < text.size() ? "..." : "");
          col = col - static_cast<int>(begin) + static_cast<int>(head.size());
          length = std::min(length, static_cast<int>(text.size()) - col + 1);
        }
        // a control character or a byte that is not UTF-8 is one '?', so the
        // caret stays under its column (a byte-order mark is dropped)
        {
          std::string printable;
          for (size_t i = 0; i < text.size();) {
            const size_t bytes = utf8SequenceAt(text, i);
            if (bytes == 0 || isControlCharacter(static_cast<unsigned char>(text[i]))) {
              printable += '?';
              ++i;
            } else {
              if (text.compare(i, 3, "\xEF\xBB\xBF") == 0) {
                if (col > 3) col -= 3;  // columns count bytes
              } else {
                printable.append(text, i, bytes);
              }
              i += bytes;
            }
          }
          text.swap(printable);
        }
        out << "  " << text << "\n  ";
        for (int i = 1; i < col && i <= static_cast<int>(text.size()); ++i) out << (text[i - 1] == '\t' ? '\t' : ' ');
        out << '^';
        for (int i = 1; i < length; ++i) out << '~';
        out << "\n";
      }
    }
    if (!d.hint.empty()) out << "  hint: " << visible(d.hint) << "\n";
  }
}

void DiagnosticSink::addSourceIfReadable(const std::string& path) {
  try {
    addSource(SourceBuffer::fromFile(path));
  } catch (const Error&) {
    // no file behind the name: the location alone
  }
}

std::string DiagnosticSink::renderMessage() const {
  std::string text = renderToString();
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text;
}

std::string DiagnosticSink::renderToString() const {
  std::ostringstream ss;
  render(ss);
  return ss.str();
}

void DiagnosticSink::throwIfErrors() const {
  if (hasErrors()) throw InputError(renderToString());
}

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closestMatch(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t bestDistance = std::string::npos;
  for (const auto& c : candidates) {
    size_t d = editDistance(name, c);
    if (d < bestDistance) {
      bestDistance = d;
      best = c;
    }
  }
  // close enough to be a typo: at most a third of the longer name, and at least 1 edit allowed
  size_t limit = std::max<size_t>(1, std::max(name.size(), best.size()) / 3);
  if (best.empty() || bestDistance > limit) return {};
  return best;
}

std::string didYouMean(const std::string& name, const std::vector<std::string>& candidates) {
  std::string m = closestMatch(name, candidates);
  return m.empty() ? std::string() : "did you mean '" + m + "'?";
}

}  // namespace semap
