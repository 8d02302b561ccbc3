// Tokenizer and operator-precedence parser of the ProbLog language.
// Positions are 1-based lines and character (not byte) columns.

#include "semap/logic/reader.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <unordered_map>

#include "semap/logic/operators.hpp"

namespace semap::logic {

namespace {

enum class Tok { Name, QName, Var, Int, Float, Str, Punct, End, Eof };

struct Token {
  Tok kind = Tok::Eof;
  std::string text;
  int64_t ival = 0;
  double fval = 0;
  int line = 1, col = 1;
  bool layoutBefore = false;
  bool onlyNegated = false;  // Int 2^63: readable only as -9223372036854775808
};

struct ParseError {
  int line, col;
  std::string message;
};

bool isSymbolChar(char c) {
  switch (c) {
    case '+': case '-': case '*': case '/': case '\\': case '^': case '<': case '>': case '=':
    case '~': case ':': case '.': case '?': case '@': case '#': case '&': case '$':
      return true;
    default:
      return false;
  }
}
bool isAlnum(unsigned char c) { return std::isalnum(c) || c == '_' || c >= 0x80; }

class Lexer {
 public:
  explicit Lexer(const std::string& text) : s_(text) {}

  // Tokenizes everything; on a lexical error stores it and stops.
  std::vector<Token> run(ParseError*& error) {
    std::vector<Token> out;
    for (;;) {
      bool layout = skipLayout();
      if (err_) break;
      Token t;
      t.layoutBefore = layout;
      t.line = line_;
      t.col = col_;
      if (i_ >= s_.size()) {
        t.kind = Tok::Eof;
        out.push_back(t);
        break;
      }
      const size_t start = i_;
      if (!lexOne(t)) break;
      // a number keeps its source text, for messages that quote the token
      if ((t.kind == Tok::Int || t.kind == Tok::Float) && t.text.empty()) t.text = s_.substr(start, i_ - start);
      out.push_back(std::move(t));
    }
    if (err_) {
      error = &*err_;
      Token e;
      e.kind = Tok::Eof;
      e.line = line_;
      e.col = col_;
      out.push_back(e);
    }
    return out;
  }
  std::unique_ptr<ParseError> err_;

 private:
  char peek(size_t k = 0) const { return i_ + k < s_.size() ? s_[i_ + k] : '\0'; }
  void advance() {
    if (i_ >= s_.size()) return;
    unsigned char c = static_cast<unsigned char>(s_[i_]);
    ++i_;
    // a line ends at LF, CR LF or a lone CR (old Mac text)
    if (c == '\n' || (c == '\r' && peek() != '\n')) {
      ++line_;
      col_ = 1;
    } else if ((c & 0xC0) != 0x80) {
      ++col_;  // columns count characters: UTF-8 continuation bytes do not advance
    }
  }
  void fail(int line, int col, std::string msg) {
    if (!err_) err_ = std::make_unique<ParseError>(ParseError{line, col, std::move(msg)});
  }
  bool skipLayout() {
    bool any = false;
    for (;;) {
      char c = peek();
      if (c == '\0' && i_ >= s_.size()) return any;
      if (std::isspace(static_cast<unsigned char>(c))) {
        advance();
        any = true;
      } else if (c == '%') {
        while (i_ < s_.size() && peek() != '\n' && peek() != '\r') advance();
        any = true;
      } else if (c == '/' && peek(1) == '*') {
        int l = line_, co = col_;
        advance();
        advance();
        for (;;) {
          if (i_ >= s_.size()) {
            fail(l, co, "unmatched character '/*': the comment is not closed");
            return any;
          }
          if (peek() == '*' && peek(1) == '/') {
            advance();
            advance();
            break;
          }
          advance();
        }
        any = true;
      } else {
        return any;
      }
    }
  }
  // Reads an escape after a backslash inside quotes; returns false on error.
  bool escape(std::string& out) {
    char c = peek();
    advance();
    switch (c) {
      case 'n': out += '\n'; return true;
      case 't': out += '\t'; return true;
      case 'r': out += '\r'; return true;
      case 'a': out += '\a'; return true;
      case 'b': out += '\b'; return true;
      case 'f': out += '\f'; return true;
      case 'v': out += '\v'; return true;
      case '0': out += '\0'; return true;
      case '\\': case '\'': case '"': case '`': out += c; return true;
      case '\n': return true;  // line continuation
      case 'x': {
        std::string hex;
        while (std::isxdigit(static_cast<unsigned char>(peek()))) {
          hex += peek();
          advance();
        }
        if (peek() == '\\') advance();
        out += static_cast<char>(std::strtol(hex.c_str(), nullptr, 16));
        return true;
      }
      default: out += c; return true;
    }
  }
  bool quoted(Token& t, char q) {
    int l = line_, co = col_;
    advance();
    std::string text;
    for (;;) {
      if (i_ >= s_.size()) {
        fail(l, co, std::string("unmatched character '") + q + "': the quoted text is not closed");
        return false;
      }
      char c = peek();
      if (c == q) {
        if (peek(1) == q) {
          text += q;
          advance();
          advance();
          continue;
        }
        advance();
        break;
      }
      if (c == '\\') {
        advance();
        escape(text);
        continue;
      }
      text += c;
      advance();
    }
    t.text = std::move(text);
    return true;
  }
  bool lexOne(Token& t) {
    char c = peek();
    unsigned char uc = static_cast<unsigned char>(c);
    if (std::isdigit(uc)) return number(t);
    if (uc >= 0x80 || std::islower(uc)) {
      t.kind = Tok::Name;
      while (i_ < s_.size() && isAlnum(static_cast<unsigned char>(peek()))) {
        t.text += peek();
        advance();
      }
      return true;
    }
    if (std::isupper(uc) || c == '_') {
      t.kind = Tok::Var;
      while (i_ < s_.size() && isAlnum(static_cast<unsigned char>(peek()))) {
        t.text += peek();
        advance();
      }
      return true;
    }
    if (c == '\'') {
      t.kind = Tok::QName;
      return quoted(t, '\'');
    }
    if (c == '"' || c == '`') {
      t.kind = Tok::Str;
      return quoted(t, c);
    }
    if (c == '(' || c == ')' || c == '[' || c == ']' || c == '{' || c == '}' || c == ',' || c == '|') {
      t.kind = Tok::Punct;
      t.text = c;
      advance();
      if (c == '|' && peek() == '|') {
        t.kind = Tok::Name;
        t.text = "||";
        advance();
      }
      return true;
    }
    if (c == '!' || c == ';') {
      t.kind = Tok::Name;
      t.text = c;
      advance();
      return true;
    }
    if (c == '.') {
      char n = peek(1);
      if (n == '\0' || std::isspace(static_cast<unsigned char>(n)) || n == '%') {
        t.kind = Tok::End;
        t.text = ".";
        advance();
        return true;
      }
    }
    if (isSymbolChar(c)) {
      t.kind = Tok::Name;
      size_t k = 0;
      while (i_ + k < s_.size() && isSymbolChar(s_[i_ + k])) ++k;
      std::string seq = s_.substr(i_, k);
      // "+." before layout is '+' and the full stop, unless the whole is an operator (=..)
      if (k > 1 && seq.back() == '.') {
        char n = i_ + k < s_.size() ? s_[i_ + k] : '\0';
        bool layout = n == '\0' || std::isspace(static_cast<unsigned char>(n)) || n == '%';
        if (layout && !infixOp(seq) && !prefixOp(seq)) --k;
      }
      // "?::a" is "?" then "::": DTProbLog's decision annotation (ProbLog2 reads it so)
      if (k > 1 && s_.compare(i_, 3, "?::") == 0) k = 1;
      // "::\\+" is "::" then "\\+": split an unknown sequence after its longest operator prefix
      if (k > 1 && !infixOp(s_.substr(i_, k)) && !prefixOp(s_.substr(i_, k))) {
        for (size_t j = k - 1; j >= 1; --j) {
          std::string pre = s_.substr(i_, j), rest = s_.substr(i_ + j, k - j);
          if ((infixOp(pre) || prefixOp(pre)) && (infixOp(rest) || prefixOp(rest))) {
            k = j;
            break;
          }
        }
      }
      for (size_t j = 0; j < k; ++j) {
        t.text += peek();
        advance();
      }
      return true;
    }
    fail(line_, col_, std::string("unexpected character '") + c + "'");
    return false;
  }
  bool number(Token& t) {
    std::string digits;
    if (peek() == '0' && peek(1) == '\'') {
      advance();
      advance();
      std::string ch;
      if (peek() == '\\') {
        advance();
        escape(ch);
      } else if (peek() == '\'' && peek(1) == '\'') {
        ch = "'";
        advance();
        advance();
      } else {
        ch = peek();
        advance();
      }
      t.kind = Tok::Int;
      t.ival = static_cast<unsigned char>(ch.empty() ? 0 : ch[0]);
      return true;
    }
    if (peek() == '0' && (peek(1) == 'x' || peek(1) == 'o' || peek(1) == 'b')) {
      int base = peek(1) == 'x' ? 16 : peek(1) == 'o' ? 8 : 2;
      auto ok = [&](char c) {
        return base == 16 ? std::isxdigit(static_cast<unsigned char>(c)) != 0
                          : (c >= '0' && c < static_cast<char>('0' + base));
      };
      if (ok(peek(2))) {
        advance();
        advance();
        while (ok(peek())) {
          digits += peek();
          advance();
        }
        errno = 0;
        unsigned long long v = std::strtoull(digits.c_str(), nullptr, base);
        return integer(t, v, errno == ERANGE, (base == 16 ? "0x" : base == 8 ? "0o" : "0b") + digits);
      }
    }
    while (std::isdigit(static_cast<unsigned char>(peek())) || peek() == '_') {
      if (peek() != '_') digits += peek();
      advance();
    }
    bool isFloat = false;
    if (peek() == '.' && std::isdigit(static_cast<unsigned char>(peek(1)))) {
      isFloat = true;
      digits += '.';
      advance();
      while (std::isdigit(static_cast<unsigned char>(peek()))) {
        digits += peek();
        advance();
      }
    }
    if ((peek() == 'e' || peek() == 'E') &&
        (std::isdigit(static_cast<unsigned char>(peek(1))) ||
         ((peek(1) == '+' || peek(1) == '-') && std::isdigit(static_cast<unsigned char>(peek(2)))))) {
      isFloat = true;
      digits += 'e';
      advance();
      if (peek() == '+' || peek() == '-') {
        digits += peek();
        advance();
      }
      while (std::isdigit(static_cast<unsigned char>(peek()))) {
        digits += peek();
        advance();
      }
    }
    if (isFloat) {
      t.kind = Tok::Float;
      t.fval = std::strtod(digits.c_str(), nullptr);
    } else {
      errno = 0;
      unsigned long long v = std::strtoull(digits.c_str(), nullptr, 10);
      return integer(t, v, errno == ERANGE, digits);
    }
    return true;
  }
  // An integer literal of value v (`range`: it does not fit 64 bits unsigned).
  // Integers are 64-bit: beyond that the literal is an error, not a float or a
  // wrapped value (ProbLog2's are unbounded). 2^63 is accepted only after a
  // minus sign (the parser checks).
  bool integer(Token& t, unsigned long long v, bool range, const std::string& text) {
    constexpr unsigned long long kMinMagnitude = 9223372036854775808ULL;  // 2^63
    if (range || v > kMinMagnitude) {
      fail(t.line, t.col,
           "the integer " + text +
               " is out of range (integers are 64-bit: -9223372036854775808..9223372036854775807)");
      return false;
    }
    t.kind = Tok::Int;
    if (v == kMinMagnitude) {
      t.ival = INT64_MIN;
      t.onlyNegated = true;
    } else {
      t.ival = static_cast<int64_t>(v);
    }
    return true;
  }

  const std::string& s_;
  size_t i_ = 0;
  int line_ = 1, col_ = 1;
};

class Parser {
 public:
  Parser(TermStore& store, const std::vector<Token>& toks, size_t begin, size_t end)
      : st_(store), t_(toks), i_(begin), end_(end) {}

  // Parses one clause ending at the End token at end_.
  TermId clause(std::vector<std::string>& varNames, std::vector<TermSite>& sites) {
    int prec = 0;
    TermId t = parse(1200, prec);
    if (i_ < end_) {
      const Token& k = t_[i_];
      if (k.kind == Tok::End || k.kind == Tok::Eof) throw ParseError{k.line, k.col, "incomplete statement"};
      throw ParseError{k.line, k.col, "expected an operator or '.' before '" + k.text + "'"};
    }
    varNames = names_;
    // the body's sites: those recorded after the neck (a rule), all (a directive), none (a fact)
    const bool rule = st_.tag(t) == TermTag::Compound && st_.arity(t) == 2 &&
                      (st_.name(t) == st_.sNeck || st_.name(t) == st_.sLeftArrow);
    const bool directive = st_.tag(t) == TermTag::Compound && st_.arity(t) == 1 && st_.name(t) == st_.sNeck;
    if (rule || directive) {
      const size_t from = rule ? neckSite_ : 0;
      sites.assign(sites_.begin() + static_cast<long>(std::min(from, sites_.size())), sites_.end());
      std::stable_sort(sites.begin(), sites.end(), [](const TermSite& a, const TermSite& b) {
        return std::make_pair(a.line, a.column) < std::make_pair(b.line, b.column);
      });
    }
    return t;
  }

 private:
  const Token& cur() const { return t_[i_]; }
  bool atEnd() const { return i_ >= end_; }
  [[noreturn]] void incomplete() const {
    const Token& k = t_[end_];
    if (k.kind == Tok::Eof) throw ParseError{k.line, k.col, "incomplete statement: the clause has no final '.'"};
    throw ParseError{k.line, k.col, "incomplete statement before '.'"};
  }
  bool isPunct(const char* p) const { return !atEnd() && cur().kind == Tok::Punct && cur().text == p; }
  void expect(const char* p) {
    if (atEnd()) incomplete();
    if (!isPunct(p)) {
      const Token& k = cur();
      if (k.kind == Tok::Punct)
        throw ParseError{k.line, k.col, "unexpected character '" + k.text + "', expected '" + p + "'"};
      throw ParseError{k.line, k.col, "expected an operator or '" + std::string(p) + "' before '" + k.text + "'"};
    }
    ++i_;
  }
  TermId variable(const std::string& name) {
    if (name == "_") {
      names_.push_back("_");
      return st_.var(static_cast<uint32_t>(names_.size() - 1));
    }
    auto it = vars_.find(name);
    if (it != vars_.end()) return st_.var(it->second);
    auto idx = static_cast<uint32_t>(names_.size());
    names_.push_back(name);
    vars_.emplace(name, idx);
    return st_.var(idx);
  }
  // Can the current token start a term?
  bool termStart() const {
    if (atEnd()) return false;
    const Token& k = cur();
    switch (k.kind) {
      case Tok::Var: case Tok::Int: case Tok::Float: case Tok::Str: case Tok::QName: return true;
      case Tok::Name: return !infixOp(k.text) || prefixOp(k.text) ||
                             (i_ + 1 < end_ && t_[i_ + 1].kind == Tok::Punct && t_[i_ + 1].text == "(" &&
                              !t_[i_ + 1].layoutBefore);
      case Tok::Punct: return k.text == "(" || k.text == "[" || k.text == "{";
      default: return false;
    }
  }
  std::vector<TermId> arglist(std::vector<size_t>* argSites = nullptr) {
    std::vector<TermId> args;
    for (;;) {
      int p;
      args.push_back(parse(999, p));
      if (argSites) argSites->push_back(sites_.size() - 1);  // parse() pushed the argument's site last
      if (isPunct(",")) {
        ++i_;
        continue;
      }
      expect(")");
      return args;
    }
  }
  TermId primary(int maxPrec, int& prec) {
    if (atEnd()) incomplete();
    const Token& k = cur();
    prec = 0;
    switch (k.kind) {
      case Tok::Int:
        if (k.onlyNegated)
          throw ParseError{k.line, k.col,
                           "the integer 9223372036854775808 is out of range (integers are 64-bit: "
                           "-9223372036854775808..9223372036854775807)"};
        ++i_;
        return st_.integer(k.ival);
      case Tok::Float: ++i_; return st_.floating(k.fval);
      case Tok::Var: ++i_; return variable(k.text);
      case Tok::Str: ++i_; return st_.string(k.text);
      case Tok::Punct: {
        if (k.text == "(") {
          ++i_;
          int p;
          TermId t = parse(1200, p);
          expect(")");
          return t;
        }
        if (k.text == "[") {
          ++i_;
          if (isPunct("]")) {
            ++i_;
            return functional(st_.sNil);
          }
          std::vector<TermId> items;
          TermId tail = st_.nil();
          for (;;) {
            int p;
            items.push_back(parse(999, p));
            if (isPunct(",")) {
              ++i_;
              continue;
            }
            if (isPunct("|")) {
              ++i_;
              tail = parse(999, p);
              // ProbLog accepts [a|b,c] and [a|b|c]: the rest joins the tail.
              while (isPunct(",") || isPunct("|")) {
                SymbolId op = cur().text == "," ? st_.sComma : st_.sSemicolon;
                ++i_;
                TermId more = parse(999, p);
                TermId a[2] = {tail, more};
                tail = st_.compound(op, a, 2);
              }
            }
            expect("]");
            break;
          }
          return st_.list(items, tail);
        }
        if (k.text == "{") {
          ++i_;
          if (isPunct("}")) {
            ++i_;
            return st_.atom(st_.sCurly);
          }
          int p;
          TermId t = parse(1200, p);
          expect("}");
          return st_.compound(st_.sCurly, &t, 1);
        }
        throw ParseError{k.line, k.col, "unexpected character '" + k.text + "'"};
      }
      case Tok::Name:
      case Tok::QName: {
        std::string name = k.text;
        const bool bare = k.kind == Tok::Name;
        ++i_;
        if (isPunct("(") && !cur().layoutBefore) return functional(st_.symbol(name));
        if (bare && name == ".") throw ParseError{k.line, k.col, "unexpected character '.'"};
        if (bare && name == "-" && !atEnd() && !cur().layoutBefore &&
            (cur().kind == Tok::Int || cur().kind == Tok::Float)) {
          const Token& n = cur();
          ++i_;
          if (n.kind == Tok::Int) return st_.integer(n.onlyNegated ? INT64_MIN : -n.ival);
          return st_.floating(-n.fval);
        }
        if (bare) {
          if (const OpDef* op = prefixOp(name)) {
            if (termStart()) {
              if (cur().kind == Tok::Name && infixOp(cur().text) &&
                  !(i_ + 1 < end_ && t_[i_ + 1].kind == Tok::Punct && t_[i_ + 1].text == "(" &&
                    !t_[i_ + 1].layoutBefore) &&
                  (i_ + 1 >= end_ || (t_[i_ + 1].kind == Tok::Name && infixOp(t_[i_ + 1].text)))) {
                throw ParseError{k.line, k.col, "ambiguous token role of '" + name + "'"};
              }
              int p = op->priority;
              if (p > maxPrec) p = 999;
              int argMax = op->type == OpType::FY ? p : p - 1;
              int ap;
              TermId a = parse(argMax, ap);
              if (name == "\\+") sites_.back().goal = true;  // \+ G: G is a goal
              prec = p;
              return st_.compound(st_.symbol(name), &a, 1);
            }
            prec = 0;
          }
        }
        return st_.atom(st_.symbol(name));
      }
      case Tok::End:
      case Tok::Eof: incomplete();
    }
    incomplete();
  }
  TermId functional(SymbolId name) {
    if (!isPunct("(") || cur().layoutBefore) return st_.atom(name);
    ++i_;
    std::vector<size_t> argSites;
    auto args = arglist(&argSites);
    // the goal arguments of the meta-predicates are goals, for error positions
    const std::string& n = st_.symbolName(name);
    const size_t k = args.size();
    auto goalArg = [&](size_t i) {
      if (i < argSites.size()) sites_[argSites[i]].goal = true;
    };
    if (n == "call" || ((n == "once" || n == "\\+" || n == "not" || n == "ignore") && k == 1) ||
        (n == "forall" && k == 2) || (n == "subquery" && k >= 2))
      goalArg(0);
    if (n == "forall" && k == 2) goalArg(1);
    if (((n == "findall" || n == "all" || n == "all_or_none" || n == "aggregate_all") && k >= 3) ||
        (n == "findall" && k == 4))
      goalArg(1);
    return st_.compound(name, args);
  }
  // The infix operator at the cursor, if the token is one.
  const OpDef* infixAtCursor(std::string& name) const {
    if (atEnd()) return nullptr;
    const Token& k = cur();
    if (k.kind == Tok::Name || (k.kind == Tok::Punct && (k.text == "," || k.text == "|"))) {
      name = k.text;
      return infixOp(name);
    }
    return nullptr;
  }
  TermId parse(int maxPrec, int& prec) {
    // every level of brackets, arguments and right operands recurses here;
    // a limit keeps a pathological clause from overflowing the stack
    struct Depth {
      int& d;
      explicit Depth(int& x) : d(++x) {}
      ~Depth() { --d; }
      Depth(const Depth&) = delete;
      Depth& operator=(const Depth&) = delete;
    } depth(depth_);
    if (depth_ > kMaxNesting) {
      const Token& k = t_[std::min(i_, end_)];
      throw ParseError{k.line, k.col,
                       "the clause nests deeper than " + std::to_string(kMaxNesting) +
                           " levels (brackets, arguments or operators); split it"};
    }
    const Token& first = t_[std::min(i_, end_)];
    auto done = [&](TermId t) {  // every parsed term is a site; the caller may mark it a goal
      sites_.push_back(TermSite{t, first.line, first.col, false});
      return t;
    };
    TermId left = primary(maxPrec, prec);
    bool leftIsLess = false;
    for (;;) {
      std::string name;
      const OpDef* op = infixAtCursor(name);
      if (!op) {
        if (!atEnd() && termStart() && cur().kind != Tok::Punct) {
          const Token& k = cur();
          throw ParseError{k.line, k.col, "expected binary operator before '" + k.text + "'"};
        }
        return done(left);
      }
      int p = op->priority;
      if (p > maxPrec) return done(left);
      int lp = op->type == OpType::YFX ? p : p - 1;
      int rp = op->type == OpType::XFY ? p : p - 1;
      const Token& opTok = cur();
      if (prec > lp) {
        // aggregate notation f<X> in a head argument (library(aggregate))
        if (name == ">" && leftIsLess && i_ + 1 <= end_ &&
            (i_ + 1 == end_ || (t_[i_ + 1].kind == Tok::Punct &&
                                (t_[i_ + 1].text == ")" || t_[i_ + 1].text == "," || t_[i_ + 1].text == "]")))) {
          ++i_;
          TermId a[2] = {st_.arg(left, 0), st_.arg(left, 1)};
          left = st_.compound(st_.sDollarAgg, a, 2);
          prec = 0;
          leftIsLess = false;
          continue;
        }
        throw ParseError{opTok.line, opTok.col, "operator priority clash at '" + name + "'"};
      }
      ++i_;
      const bool control = name == "," || name == ";" || name == "->" || name == "*->" || name == "|";
      const bool neck = name == ":-" || name == "<-";
      if (control) sites_.push_back(TermSite{left, first.line, first.col, true});
      if (neck) neckSite_ = sites_.size();
      int rprec;
      TermId right = parse(rp, rprec);
      if (control || neck) sites_.back().goal = true;  // the right operand's own site, pushed last
      SymbolId sym = name == "|" ? st_.sSemicolon : st_.symbol(name);
      TermId a[2] = {left, right};
      left = st_.compound(sym, a, 2);
      prec = p;
      leftIsLess = name == "<";
    }
  }

  static constexpr int kMaxNesting = kMaxTermNesting;
  int depth_ = 0;
  TermStore& st_;
  const std::vector<Token>& t_;
  size_t i_, end_;
  std::vector<std::string> names_;
  std::unordered_map<std::string, uint32_t> vars_;
  std::vector<TermSite> sites_;
  size_t neckSite_ = 0;  ///< sites_ before the body of a rule
};

// Checks bracket balance of tokens [begin, end); throws the first problem.
void checkBrackets(const std::vector<Token>& toks, size_t begin, size_t end) {
  std::vector<size_t> stack;
  for (size_t i = begin; i < end; ++i) {
    const Token& t = toks[i];
    if (t.kind != Tok::Punct) continue;
    const std::string& c = t.text;
    if (c == "(" || c == "[" || c == "{") {
      stack.push_back(i);
    } else if (c == ")" || c == "]" || c == "}") {
      if (stack.empty()) throw ParseError{t.line, t.col, "unmatched character '" + c + "'"};
      const std::string& o = toks[stack.back()].text;
      bool match = (o == "(" && c == ")") || (o == "[" && c == "]") || (o == "{" && c == "}");
      if (!match) throw ParseError{t.line, t.col, "unexpected character '" + c + "' (closes '" + o + "')"};
      stack.pop_back();
    }
  }
  if (!stack.empty()) {
    const Token& o = toks[stack.back()];
    throw ParseError{o.line, o.col, "unmatched character '" + o.text + "'"};
  }
}

}  // namespace

std::vector<ReadClause> readProgram(TermStore& store, const std::shared_ptr<const SourceBuffer>& source,
                                    DiagnosticSink& sink) {
  sink.addSource(source);
  std::vector<ReadClause> out;
  Lexer lexer(source->text());
  ParseError* lexError = nullptr;
  std::vector<Token> toks = lexer.run(lexError);
  size_t start = 0;
  while (start < toks.size() && toks[start].kind != Tok::Eof) {
    size_t end = start;
    while (toks[end].kind != Tok::End && toks[end].kind != Tok::Eof) ++end;
    try {
      checkBrackets(toks, start, end);
      Parser parser(store, toks, start, end);
      ReadClause rc;
      rc.term = parser.clause(rc.variables, rc.sites);
      if (toks[end].kind == Tok::Eof && !lexError) {
        const Token& k = toks[end];
        throw ParseError{k.line, k.col, "incomplete statement: the clause has no final '.'"};
      }
      rc.location = SourceLocation{source->name(), toks[start].line, toks[start].col, 1};
      out.push_back(std::move(rc));
    } catch (const ParseError& e) {
      if (!(lexError && toks[end].kind == Tok::Eof)) {
        sink.error(SourceLocation{source->name(), e.line, e.col, 1}, e.message);
      }
    }
    if (toks[end].kind == Tok::Eof) break;
    start = end + 1;
  }
  if (lexError) sink.error(SourceLocation{source->name(), lexError->line, lexError->col, 1}, lexError->message);
  return out;
}

TermId readTerm(TermStore& store, const std::string& text, std::vector<std::string>* variables) {
  std::string t = text;
  // add the full stop the clause reader wants
  size_t last = t.find_last_not_of(" \t\r\n");
  if (last == std::string::npos || t[last] != '.') t += " .";
  else t += " ";
  auto src = std::make_shared<SourceBuffer>("<term>", t);
  DiagnosticSink sink;
  auto clauses = readProgram(store, src, sink);
  if (sink.hasErrors()) sink.throwIfErrors();
  if (clauses.size() != 1) throw InputError("<term>: expected exactly one term in '" + text + "'");
  if (variables) *variables = clauses[0].variables;
  return clauses[0].term;
}

}  // namespace semap::logic
