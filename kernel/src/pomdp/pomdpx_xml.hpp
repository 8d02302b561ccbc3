#pragma once
// The small XML parser under the POMDPX reader (pomdpx_reader.cpp): an element
// tree whose text runs, attribute values and closing tags keep their source
// offsets, so every error can name the line and column of the word at fault.

#include <algorithm>
#include <cctype>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"

namespace semap::pomdp::xml {

/// One whitespace-separated word of an element's text and where it starts,
/// so that a bad value is reported at itself rather than at its element.
struct Token {
  std::string text;   // entities decoded
  size_t at = 0;      // source offset of its first byte
  size_t length = 1;  // its length in the source, for the caret
};

struct Attribute {
  std::string value;
  size_t at = 0;  // offset of the value's first byte (after the quote)
};

struct Element {
  std::string name;
  std::map<std::string, Attribute> attributes;
  std::vector<std::unique_ptr<Element>> children;
  std::vector<std::pair<size_t, size_t>> text;  // [begin, end) of each run of character data
  size_t at = 0;                                // offset of '<'
  size_t endAt = 0;                             // offset of its closing tag, or of the "/>" of an empty element
  const Element* child(const std::string& n) const {
    for (const auto& c : children)
      if (c->name == n) return c.get();
    return nullptr;
  }
};

inline bool isSpace(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

class XmlParser {
 public:
  XmlParser(std::shared_ptr<const SourceBuffer> src, DiagnosticSink& sink) : src_(std::move(src)), text_(src_->text()), sink_(sink) {}

  std::unique_ptr<Element> parseDocument() {
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // a UTF-8 byte-order mark
    skipMisc();
    auto root = element();
    skipMisc();
    if (pos_ < text_.size()) fail(pos_, "unexpected text after the root element");
    return root;
  }

  [[noreturn]] void fail(const SourceLocation& where, const std::string& message, const std::string& hint = {}) {
    sink_.error(where, message, hint);
    sink_.throwIfErrors();
    throw InputError(message);  // unreachable
  }
  [[noreturn]] void fail(size_t offset, const std::string& message) { fail(loc(offset), message); }
  [[noreturn]] void fail(const Token& t, const std::string& message, const std::string& hint = {}) {
    fail(loc(t), message, hint);
  }

  SourceLocation loc(size_t offset) const { return src_->locationOf(offset); }
  SourceLocation loc(const Token& t) const {
    SourceLocation l = src_->locationOf(t.at);
    l.length = static_cast<int>(std::clamp<size_t>(t.length, 1, 1000));
    return l;
  }

  /// Calls f(const Token&) for each whitespace-separated word of e's text
  /// (text around a child or a comment joins as the decoded text would).
  template <class F>
  void forEachToken(const Element& e, F&& f) const {
    Token t;
    bool open = false;
    for (const auto& [begin, end] : e.text) {
      size_t i = begin;
      while (i < end) {
        if (isSpace(text_[i])) {
          if (open) f(static_cast<const Token&>(t));
          open = false;
          ++i;
          continue;
        }
        size_t j = i;
        while (j < end && !isSpace(text_[j])) ++j;
        if (!open) {
          t.text.clear();
          t.at = i;
          t.length = j - i;
          open = true;
        }
        appendDecoded(t.text, i, j);
        i = j;
      }
    }
    if (open) f(static_cast<const Token&>(t));
  }

  std::vector<Token> tokens(const Element& e) const {
    std::vector<Token> out;
    forEachToken(e, [&](const Token& t) { out.push_back(t); });
    return out;
  }

  /// The word of the source that starts at `offset` (for a value kept only by its offset).
  Token tokenAt(size_t offset) const {
    size_t end = offset;
    while (end < text_.size() && !isSpace(text_[end]) && text_[end] != '<') ++end;
    Token t;
    t.at = offset;
    t.length = end - offset;
    appendDecoded(t.text, offset, end);
    return t;
  }

 private:
  void skipSpace() {
    while (pos_ < text_.size() && isSpace(text_[pos_])) ++pos_;
  }
  void skipMisc() {
    while (true) {
      skipSpace();
      if (text_.compare(pos_, 4, "<!--") == 0) {
        size_t e = text_.find("-->", pos_);
        if (e == std::string::npos) fail(pos_, "comment is not closed");
        pos_ = e + 3;
      } else if (text_.compare(pos_, 2, "<?") == 0) {
        size_t e = text_.find("?>", pos_);
        if (e == std::string::npos) fail(pos_, "declaration is not closed");
        pos_ = e + 2;
      } else {
        return;
      }
    }
  }
  static bool nameChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' || c == '.';
  }
  /// Appends text_[begin, end) to `out` with the five predefined entities decoded.
  void appendDecoded(std::string& out, size_t begin, size_t end) const {
    for (size_t i = begin; i < end; ++i) {
      if (text_[i] == '&') {
        // the longest entity is "&quot;": a nearer ';' only, so a run of '&' stays linear
        const size_t e = std::string_view(text_.data() + i, std::min<size_t>(end - i, 6)).find(';');
        if (e != std::string_view::npos) {
          const std::string_view ent(text_.data() + i + 1, e - 1);
          const char* rep = ent == "lt" ? "<" : ent == "gt" ? ">" : ent == "amp" ? "&" : ent == "quot" ? "\"" : ent == "apos" ? "'" : nullptr;
          if (rep) {
            out += rep;
            i += e;
            continue;
          }
        }
      }
      out += text_[i];
    }
  }

  std::unique_ptr<Element> element() {
    if (pos_ >= text_.size() || text_[pos_] != '<') fail(pos_, "expected an element");
    // POMDPX nests a handful of levels; a limit keeps a pathological file
    // from overflowing the stack here (and in the tree's destructor)
    if (depth_ >= kMaxDepth) fail(pos_, "elements nest deeper than " + std::to_string(kMaxDepth) + " levels");
    ++depth_;
    struct Leave {
      int& d;
      ~Leave() { --d; }
    } leave{depth_};
    auto e = std::make_unique<Element>();
    e->at = pos_++;
    size_t n = pos_;
    while (pos_ < text_.size() && nameChar(text_[pos_])) ++pos_;
    e->name = text_.substr(n, pos_ - n);
    if (e->name.empty()) fail(e->at, "malformed tag");
    while (true) {
      skipSpace();
      if (pos_ >= text_.size()) fail(e->at, "tag <" + e->name + "> is not closed");
      if (text_.compare(pos_, 2, "/>") == 0) {
        e->endAt = pos_;
        pos_ += 2;
        return e;
      }
      if (text_[pos_] == '>') {
        ++pos_;
        break;
      }
      size_t an = pos_;
      while (pos_ < text_.size() && nameChar(text_[pos_])) ++pos_;
      std::string attr = text_.substr(an, pos_ - an);
      if (attr.empty()) fail(pos_, "malformed attribute in <" + e->name + ">");
      skipSpace();
      if (pos_ >= text_.size() || text_[pos_] != '=') fail(an, "attribute " + attr + " has no value");
      ++pos_;
      skipSpace();
      if (pos_ >= text_.size() || (text_[pos_] != '"' && text_[pos_] != '\'')) fail(pos_, "attribute value must be quoted");
      const char q = text_[pos_];
      size_t ve = text_.find(q, pos_ + 1);
      if (ve == std::string::npos) fail(pos_, "attribute value is not closed");
      Attribute a;
      a.at = pos_ + 1;
      appendDecoded(a.value, pos_ + 1, ve);
      e->attributes[attr] = std::move(a);
      pos_ = ve + 1;
    }
    // content
    while (true) {
      size_t lt = text_.find('<', pos_);
      if (lt == std::string::npos) fail(e->at, "<" + e->name + "> is not closed");
      if (lt > pos_) e->text.emplace_back(pos_, lt);
      pos_ = lt;
      if (text_.compare(pos_, 4, "<!--") == 0) {
        size_t c = text_.find("-->", pos_);
        if (c == std::string::npos) fail(pos_, "comment is not closed");
        pos_ = c + 3;
        continue;
      }
      if (text_.compare(pos_, 2, "</") == 0) {
        size_t n2 = pos_ + 2;
        size_t e2 = text_.find('>', n2);
        if (e2 == std::string::npos) fail(pos_, "closing tag is not closed");
        std::string closing = text_.substr(n2, e2 - n2);
        while (!closing.empty() && isSpace(closing.back())) closing.pop_back();
        if (closing != e->name) fail(pos_, "</" + closing + "> closes <" + e->name + ">");
        e->endAt = pos_;
        pos_ = e2 + 1;
        return e;
      }
      e->children.push_back(element());
    }
  }

  std::shared_ptr<const SourceBuffer> src_;
  const std::string& text_;
  DiagnosticSink& sink_;
  size_t pos_ = 0;
  static constexpr int kMaxDepth = 200;
  int depth_ = 0;
};

}  // namespace semap::pomdp::xml
