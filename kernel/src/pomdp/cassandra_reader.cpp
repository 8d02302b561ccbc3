// Reader of Cassandra's `.pomdp` format (see docs/pomdp-formats.md).
//
// The file is tokenised once (words and ':'; '#' starts a comment; newlines
// carry no meaning). Entries of T and O are logged as (action, from, to,
// sequence) triplets with a per-row "cleared at" sequence for row and matrix
// assignments; sorting the log and keeping the last assignment of each
// entry gives Cassandra's "later entries overwrite earlier ones" semantics
// without dense |S|x|S| storage. R(s,a,s',o) is kept per (a,s) cell as a base
// value, an optional dense |S|x|O| table and a short list of overrides, and
// reduced to R(s,a) by expectation over T and O at the end.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/pomdp/io.hpp"
#include "semap/pomdp/model_file.hpp"

namespace semap::pomdp {

namespace {

struct Token {
  uint32_t begin = 0, end = 0;
  int line = 0, column = 0;
  bool colon = false;
};

struct Triplet {
  int32_t a, row, col;
  uint32_t seq;
  double value;
};

struct Override {
  int32_t next, obs;  // -1 = any
  double value;
};

struct RewardCell {
  double base = 0;
  int32_t dense = -1;  // index into denseTables
  std::vector<Override> overrides;
};

constexpr int kAll = -1;
constexpr size_t kMaxErrors = 10;
constexpr long kMaxCount = kMaxDeclaredCount;  // states, actions or observations
// action-state pairs: the reader keeps ~56 bytes for each while it reads
constexpr size_t kMaxCells = 20000000;
// probabilities of T and O the entries set, each kept (24 bytes) until the
// end: a few words ('T: * uniform' over 65 536 states) could ask for 10^9
constexpr size_t kMaxEntries = 50000000;

bool isInteger(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

/// "-2", "+3": a count with a sign, which no name can be (names start with a letter).
bool isSignedInteger(std::string_view s) { return s.size() > 1 && (s[0] == '-' || s[0] == '+') && isInteger(s.substr(1)); }

std::string fmtNumber(double x) {
  std::ostringstream ss;
  ss.precision(10);
  ss << x;
  return ss.str();
}

class Parser {
 public:
  Parser(std::shared_ptr<const SourceBuffer> source, const PomdpReadOptions& options)
      : src_(std::move(source)), text_(src_->text()), options_(options) {
    sink_.addSource(src_);
  }

  Model parse() {
    tokenize();
    while (pos_ < toks_.size()) statement();
    finish();
    return std::move(model_);
  }

 private:
  // ---- tokens ---------------------------------------------------------------
  void tokenize() {
    toks_.reserve(text_.size() / 4);
    int line = 1;
    size_t lineStart = 0;
    const size_t n = text_.size();
    size_t i = text_.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;  // a UTF-8 byte-order mark
    // a line ends at '\n', or at a '\r' no '\n' follows (old Mac files), as
    // SourceBuffer counts lines for the quoted source
    auto lineEnd = [&](size_t k) {
      return text_[k] == '\n' || (text_[k] == '\r' && (k + 1 == n || text_[k + 1] != '\n'));
    };
    while (i < n) {
      char c = text_[i];
      if (lineEnd(i)) {
        ++line;
        lineStart = ++i;
        continue;
      }
      if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++i;
        continue;
      }
      if (c == '#') {
        while (i < n && !lineEnd(i)) ++i;
        continue;
      }
      Token t;
      t.begin = static_cast<uint32_t>(i);
      t.line = line;
      t.column = static_cast<int>(i - lineStart) + 1;
      if (c == ':') {
        t.colon = true;
        ++i;
      } else {
        while (i < n) {
          char d = text_[i];
          if (d == ' ' || d == '\t' || d == '\r' || d == '\n' || d == ':' || d == '#' || d == '\f' || d == '\v') break;
          ++i;
        }
      }
      t.end = static_cast<uint32_t>(i);
      toks_.push_back(t);
    }
    endLine_ = line;
    endColumn_ = static_cast<int>(n - lineStart) + 1;
  }

  std::string_view word(size_t i) const {
    return std::string_view(text_).substr(toks_[i].begin, toks_[i].end - toks_[i].begin);
  }
  bool atEnd() const { return pos_ >= toks_.size(); }
  bool isColon(size_t i) const { return i < toks_.size() && toks_[i].colon; }

  SourceLocation loc(size_t i) const {
    if (i >= toks_.size()) return {src_->name(), endLine_, endColumn_, 1};
    const Token& t = toks_[i];
    return {src_->name(), t.line, t.column, static_cast<int>(std::max<uint32_t>(1, t.end - t.begin))};
  }

  [[noreturn]] void fail(size_t i, const std::string& message, const std::string& hint = {}) {
    sink_.error(loc(i), message, hint);
    sink_.throwIfErrors();
    throw InputError(message);  // unreachable
  }

  std::string describe(size_t i) const {
    if (i >= toks_.size()) return "the end of the file";
    if (toks_[i].colon) return "':'";
    return "'" + std::string(word(i)) + "'";
  }

  bool isKeyword(std::string_view w) const {
    return w == "discount" || w == "values" || w == "states" || w == "actions" || w == "observations" ||
           w == "start" || w == "T" || w == "O" || w == "R";
  }
  /// True when token i begins a new declaration or entry.
  bool isStatementStart(size_t i) const {
    if (i >= toks_.size() || toks_[i].colon) return false;
    std::string_view w = word(i);
    if (!isKeyword(w)) return false;
    if (isColon(i + 1)) return true;
    if (w == "start" && i + 1 < toks_.size() && (word(i + 1) == "include" || word(i + 1) == "exclude")) return true;
    return false;
  }

  void expectColon(const char* after) {
    if (!isColon(pos_)) fail(pos_, std::string("expected ':' after '") + after + "', found " + describe(pos_));
    ++pos_;
  }

  bool tryNumber(size_t i, double& out) const {
    if (i >= toks_.size() || toks_[i].colon) return false;
    const char* b = text_.data() + toks_[i].begin;
    const char* e = text_.data() + toks_[i].end;
    char* stop = nullptr;
    out = std::strtod(b, &stop);
    return stop == e && std::isfinite(out);
  }
  /// A word strtod reads whole as inf or NaN ('nan', 'inf', '1e999'): said as
  /// such where a number is expected, as the POMDPX and policy readers do.
  void refuseNonFinite(size_t i) {
    if (i >= toks_.size() || toks_[i].colon) return;
    const char* b = text_.data() + toks_[i].begin;
    char* stop = nullptr;
    const double v = std::strtod(b, &stop);
    if (stop == text_.data() + toks_[i].end && !std::isfinite(v))
      fail(i, "'" + std::string(word(i)) + "' is not a finite number");
  }

  double number(const std::string& what) {
    double v;
    if (!tryNumber(pos_, v)) {
      refuseNonFinite(pos_);
      fail(pos_, "expected " + what + ", found " + describe(pos_));
    }
    ++pos_;
    return v;
  }

  double probability(const std::string& what) {
    size_t at = pos_;
    double v = number(what);
    if (v < 0 || v > 1 + options_.tolerance)
      fail(at, "probability " + std::string(word(at)) + " is not in [0, 1]");
    return v;
  }

  // ---- declarations ---------------------------------------------------------
  void statement() {
    size_t at = pos_;
    if (toks_[at].colon) fail(at, "unexpected ':'");
    std::string_view w = word(at);
    double dummy;
    if (!isStatementStart(at)) {
      if (tryNumber(at, dummy))
        fail(at, "unexpected number " + describe(at) + " (too many values in the entry before it?)");
      if (isKeyword(w)) fail(at + 1, "expected ':' after '" + std::string(w) + "', found " + describe(at + 1));
      static const std::vector<std::string> keywords = {"discount", "values", "states", "actions",
                                                        "observations", "start", "T", "O", "R"};
      fail(at, "expected a declaration (discount, values, states, actions, observations, start) or an entry "
               "(T, O, R), found " + describe(at),
           didYouMean(std::string(w), keywords));
    }
    ++pos_;
    if (w == "discount") {
      // twice was the last one silently, where 'states' twice is an error (audit I)
      if (haveDiscount_) fail(at, "'discount' is declared twice");
      expectColon("discount");
      size_t numAt = pos_;
      double d = number("the discount (a number)");
      if (!(d >= 0 && d <= 1)) fail(numAt, "discount " + std::string(word(numAt)) + " is not in [0, 1]");
      if (d >= 1) fail(numAt, "discount 1 is not supported: the solvers need a discount below 1");
      model_.discount = d;
      haveDiscount_ = true;
    } else if (w == "values") {
      if (haveValues_) fail(at, "'values' is declared twice");
      haveValues_ = true;
      expectColon("values");
      if (atEnd() || toks_[pos_].colon || (word(pos_) != "reward" && word(pos_) != "cost"))
        fail(pos_, "expected 'reward' or 'cost' after 'values:', found " + describe(pos_));
      cost_ = word(pos_) == "cost";
      ++pos_;
    } else if (w == "states") {
      declareNames(at, "states", model_.stateNames, stateIndex_);
    } else if (w == "actions") {
      declareNames(at, "actions", model_.actionNames, actionIndex_);
    } else if (w == "observations") {
      declareNames(at, "observations", model_.observationNames, observationIndex_);
    } else if (w == "start") {
      startDeclaration(at);
    } else {
      entry(at, w[0]);
    }
  }

  void declareNames(size_t at, const char* what, std::vector<std::string>& names,
                    std::unordered_map<std::string, int>& index) {
    expectColon(what);
    if (!names.empty()) fail(at, std::string("'") + what + "' is declared twice");
    if (sawEntry_) fail(at, std::string("'") + what + "' must be declared before the T, O and R entries");
    if (pos_ < toks_.size() && (isInteger(word(pos_)) || isSignedInteger(word(pos_))) && !toks_[pos_].colon &&
        (pos_ + 1 >= toks_.size() || isStatementStart(pos_ + 1))) {
      size_t numAt = pos_++;
      long n = std::strtol(std::string(word(numAt)).c_str(), nullptr, 10);
      if (n <= 0) fail(numAt, std::string("the number of ") + what + " must be positive");
      if (n > kMaxCount)
        fail(numAt, std::string("the number of ") + what + " is more than the reader supports (" +
                        std::to_string(kMaxCount) + ")");
      names.reserve(static_cast<size_t>(n));
      for (long i = 0; i < n; ++i) names.push_back(std::to_string(i));
    } else {
      // a word followed by ':' starts the next statement (an unknown one is reported there)
      while (pos_ < toks_.size() && !isStatementStart(pos_) && !isColon(pos_ + 1)) {
        if (toks_[pos_].colon) fail(pos_, std::string("unexpected ':' in the list of ") + what);
        std::string name(word(pos_));
        double asNumber = 0;  // an integer (of any length) or a decimal like 2.5
        if (isInteger(name) || isSignedInteger(name) || tryNumber(pos_, asNumber))
          fail(pos_, std::string("'") + name + "' in the list of " + what +
                         " is a number; give either a count (a positive integer) or names that start with a letter");
        if (!index.emplace(name, static_cast<int>(names.size())).second)
          fail(pos_, std::string("duplicate name '") + name + "' in the list of " + what);
        names.push_back(std::move(name));
        ++pos_;
      }
      if (names.empty()) fail(pos_, std::string("expected a count or names after '") + what + ":', found " + describe(pos_));
    }
  }

  void requireDeclared(size_t at, bool needActions) {
    if (model_.stateNames.empty()) fail(at, "'states:' must be declared before this");
    if (needActions && model_.actionNames.empty()) fail(at, "'actions:' must be declared before this");
    if (needActions && model_.observationNames.empty()) fail(at, "'observations:' must be declared before this");
  }

  /// A state/action/observation reference: '*', an index or a name. Returns kAll for '*'.
  int reference(const char* what, const std::vector<std::string>& names,
                const std::unordered_map<std::string, int>& index) {
    if (atEnd() || toks_[pos_].colon) fail(pos_, std::string("expected ") + what + " (a name, an index or '*'), found " + describe(pos_));
    std::string_view w = word(pos_);
    int result;
    if (w == "*") {
      result = kAll;
    } else if (isInteger(w)) {
      long i = w.size() > 9 ? -1 : std::strtol(std::string(w).c_str(), nullptr, 10);
      if (i < 0 || i >= static_cast<long>(names.size()))
        fail(pos_, std::string(what) + " index " + std::string(w) + " is out of range (there are " +
                       std::to_string(names.size()) + ", numbered from 0)");
      result = static_cast<int>(i);
    } else {
      auto it = index.find(std::string(w));
      if (it == index.end()) fail(pos_, std::string("unknown ") + what + " '" + std::string(w) + "'", didYouMean(std::string(w), names));
      result = it->second;
    }
    ++pos_;
    return result;
  }

  int stateRef() { return reference("state", model_.stateNames, stateIndex_); }
  int actionRef() { return reference("action", model_.actionNames, actionIndex_); }
  int observationRef() { return reference("observation", model_.observationNames, observationIndex_); }

  void startDeclaration(size_t at) {
    requireDeclared(at, false);
    if (haveStart_) fail(at, "'start' is declared twice");
    haveStart_ = true;
    startAt_ = at;
    const int S = numStates();
    model_.initialBelief = Vector::Zero(S);
    if (isColon(pos_)) {
      ++pos_;
      if (!atEnd() && !toks_[pos_].colon && word(pos_) == "uniform") {
        ++pos_;
        model_.initialBelief.setConstant(1.0 / S);
        return;
      }
      double v, next;
      if (tryNumber(pos_, v)) {
        // 'start: 2' meaning state 2: the grammar reads numbers here as the
        // distribution, so one number is refused with what to write instead
        if (S > 1 && isInteger(word(pos_)) && !tryNumber(pos_ + 1, next))
          fail(pos_,
               "one number after 'start:' is no distribution over the " + std::to_string(S) +
                   " states (numbers there are probabilities, one per state)",
               "for the single state " + std::string(word(pos_)) + " write 'start include: " + std::string(word(pos_)) +
                   "' or give the state's name");
        for (int s = 0; s < S; ++s) {
          double p = probabilityIn("the start distribution", s, S);
          model_.initialBelief[s] = p;
        }
        return;
      }
      int s = stateRef();
      if (s == kAll) model_.initialBelief.setConstant(1.0 / S);
      else model_.initialBelief[s] = 1.0;
      return;
    }
    bool include = word(pos_) == "include";
    ++pos_;
    expectColon(include ? "start include" : "start exclude");
    std::vector<char> listed(S, 0);
    size_t count = 0;
    while (!atEnd() && !isStatementStart(pos_)) {
      int s = stateRef();
      if (s == kAll) std::fill(listed.begin(), listed.end(), 1);
      else listed[s] = 1;
      ++count;
    }
    if (count == 0) fail(pos_, "expected states after 'start " + std::string(include ? "include" : "exclude") + ":'");
    int chosen = 0;
    for (int s = 0; s < S; ++s) chosen += (listed[s] != 0) == include;
    if (chosen == 0) fail(at, "'start exclude:' excludes every state");
    for (int s = 0; s < S; ++s)
      if ((listed[s] != 0) == include) model_.initialBelief[s] = 1.0 / chosen;
  }

  /// Reads one number of a row/matrix of `n` entries, saying how many were found when short.
  double probabilityIn(const std::string& what, size_t k, size_t n) {
    double v;
    if (!tryNumber(pos_, v)) {
      refuseNonFinite(pos_);
      fail(pos_, "expected " + std::to_string(n) + " numbers for " + what + ", found " + std::to_string(k) +
                     " and then " + describe(pos_));
    }
    return probability("a probability");
  }
  /// A reward in a row or matrix of R.
  double valueIn(const std::string& what, size_t k, size_t n) {
    double v;
    if (!tryNumber(pos_, v)) {
      refuseNonFinite(pos_);
      fail(pos_, "expected " + std::to_string(n) + " numbers for " + what + ", found " + std::to_string(k) +
                     " and then " + describe(pos_));
    }
    noteReward(pos_, v);
    ++pos_;
    return v;
  }
  /// Keeps the reward of largest magnitude and where it is, for the value-range check.
  void noteReward(size_t at, double v) {
    if (std::abs(v) > largestReward_) {
      largestReward_ = std::abs(v);
      largestRewardAt_ = at;
    }
  }
  bool keyword(const char* w) {
    if (!atEnd() && !toks_[pos_].colon && word(pos_) == w) {
      ++pos_;
      return true;
    }
    return false;
  }

  int numStates() const { return static_cast<int>(model_.stateNames.size()); }
  int numActions() const { return static_cast<int>(model_.actionNames.size()); }
  int numObservations() const { return static_cast<int>(model_.observationNames.size()); }

  std::vector<int> expand(int ref, int n) const {
    std::vector<int> out;
    if (ref == kAll) {
      out.resize(n);
      for (int i = 0; i < n; ++i) out[i] = i;
    } else {
      out.push_back(ref);
    }
    return out;
  }

  // ---- T and O entries ------------------------------------------------------
  struct Table {
    std::vector<Triplet> log;
    std::vector<uint32_t> cleared;  // per (a, row): sequence of the last row/matrix assignment
    std::vector<uint32_t> touched;  // per (a, row): sequence of the last entry touching it
  };

  void initTables(size_t at) {
    const size_t cells = static_cast<size_t>(numActions()) * numStates();
    if (cells > kMaxCells)
      fail(at, std::to_string(numActions()) + " actions x " + std::to_string(numStates()) + " states is " +
                   std::to_string(cells) + " action-state pairs, more than the reader supports (" +
                   std::to_string(kMaxCells) + ")");
    for (Table* t : {&trans_, &obs_}) {
      t->cleared.assign(cells, 0);
      t->touched.assign(cells, 0);
    }
    reward_.assign(cells, RewardCell{});
  }

  size_t cell(int a, int s) const { return static_cast<size_t>(a) * numStates() + s; }

  /// Refuses, at the entry, one that would set `count` more probabilities of
  /// `t` than kMaxEntries allows with the earlier ones (before any is kept).
  void reserveEntries(const Table& t, double count) {
    if (static_cast<double>(t.log.size()) + count <= static_cast<double>(kMaxEntries)) return;
    char amount[32];
    std::snprintf(amount, sizeof amount, "%.3g", count);
    fail(entryAt_.back(),
         std::string("this entry sets ") + amount + " probabilities of " + (&t == &trans_ ? "T" : "O") +
             "; with the earlier entries that is more than the reader supports (" + std::to_string(kMaxEntries) + ")");
  }
  /// Refuses, at its entry, a row or matrix of `count` numbers when fewer
  /// words than that are left in the file (before allocating for them).
  void needNumbers(double count, const std::string& what) {
    const double left = static_cast<double>(toks_.size() - std::min(pos_, toks_.size()));
    if (count <= left) return;
    char amount[32];
    std::snprintf(amount, sizeof amount, "%.0f", count);
    fail(entryAt_.back(), what + " needs " + amount + " numbers; the file has only " +
                              std::to_string(toks_.size() - std::min(pos_, toks_.size())) + " words left");
  }

  void put(Table& t, int a, int row, int col, double v) {
    t.log.push_back({a, row, col, seq_, v});
    t.touched[cell(a, row)] = seq_;
  }
  void clearRow(Table& t, int a, int row) {
    t.cleared[cell(a, row)] = seq_;
    t.touched[cell(a, row)] = seq_;
  }

  void entry(size_t at, char kind) {
    requireDeclared(at, true);
    if (!sawEntry_) {
      sawEntry_ = true;
      initTables(at);
    }
    ++seq_;
    entryAt_.push_back(at);  // entryAt_[seq - 1]
    expectColon(kind == 'T' ? "T" : kind == 'O' ? "O" : "R");
    const int S = numStates(), O = numObservations();
    std::vector<int> actions = expand(actionRef(), numActions());
    const std::string table(1, kind);
    if (kind == 'T' || kind == 'O') {
      Table& t = kind == 'T' ? trans_ : obs_;
      const int cols = kind == 'T' ? S : O;
      if (isColon(pos_)) {
        ++pos_;
        std::vector<int> rows = expand(stateRef(), S);
        if (isColon(pos_)) {
          ++pos_;
          int c = kind == 'T' ? stateRef() : observationRef();
          double p = probability("a probability");
          if (c == kAll && p == 0) {
            for (int a : actions)
              for (int r : rows) clearRow(t, a, r);
            return;
          }
          std::vector<int> colsList = expand(c, cols);
          reserveEntries(t, static_cast<double>(actions.size()) * static_cast<double>(rows.size()) *
                                static_cast<double>(colsList.size()));
          for (int a : actions)
            for (int r : rows)
              for (int cc : colsList) put(t, a, r, cc, p);
          return;
        }
        // a row
        if (keyword("uniform")) {
          reserveEntries(t, static_cast<double>(actions.size()) * static_cast<double>(rows.size()) * cols);
          for (int a : actions)
            for (int r : rows) {
              clearRow(t, a, r);
              for (int cc = 0; cc < cols; ++cc) put(t, a, r, cc, 1.0 / cols);
            }
          return;
        }
        if (kind == 'T' && keyword("reset")) fail(pos_ - 1, "'reset' rows are not supported");
        needNumbers(cols, "a row of " + table);
        std::vector<double> row(cols);
        for (int cc = 0; cc < cols; ++cc)
          row[cc] = probabilityIn("a row of " + table, static_cast<size_t>(cc), static_cast<size_t>(cols));
        const auto nonzeroInRow = std::count_if(row.begin(), row.end(), [](double p) { return p != 0; });
        reserveEntries(t, static_cast<double>(actions.size()) * static_cast<double>(rows.size()) *
                              static_cast<double>(nonzeroInRow));
        for (int a : actions)
          for (int r : rows) {
            clearRow(t, a, r);
            for (int cc = 0; cc < cols; ++cc)
              if (row[cc] != 0) put(t, a, r, cc, row[cc]);
          }
        return;
      }
      // a matrix
      if (keyword("uniform")) {
        reserveEntries(t, static_cast<double>(actions.size()) * S * cols);
        for (int a : actions)
          for (int r = 0; r < S; ++r) {
            clearRow(t, a, r);
            for (int cc = 0; cc < cols; ++cc) put(t, a, r, cc, 1.0 / cols);
          }
        return;
      }
      if (!atEnd() && !toks_[pos_].colon && word(pos_) == "identity") {
        if (cols != S) fail(pos_, "'identity' needs as many observations as states");
        ++pos_;
        reserveEntries(t, static_cast<double>(actions.size()) * S);
        for (int a : actions)
          for (int r = 0; r < S; ++r) {
            clearRow(t, a, r);
            put(t, a, r, r, 1.0);
          }
        return;
      }
      std::vector<std::pair<size_t, double>> nonzero;                           // (r * cols + c, p)
      const size_t total = static_cast<size_t>(S) * static_cast<size_t>(cols);  // int overflowed at 65 536^2
      const std::string matrixName =
          "a matrix of " + table + " (" + std::to_string(S) + "x" + std::to_string(cols) + ")";
      needNumbers(static_cast<double>(total), matrixName);
      for (size_t k = 0; k < total; ++k) {
        double p = probabilityIn(matrixName, k, total);
        if (p != 0) nonzero.emplace_back(k, p);
      }
      reserveEntries(t, static_cast<double>(actions.size()) * static_cast<double>(nonzero.size()));
      for (int a : actions) {
        for (int r = 0; r < S; ++r) clearRow(t, a, r);
        for (auto& [k, p] : nonzero)
          put(t, a, static_cast<int>(k / static_cast<size_t>(cols)), static_cast<int>(k % static_cast<size_t>(cols)),
              p);
      }
      return;
    }
    // R
    if (!isColon(pos_)) fail(pos_, "expected ':' and a start state after 'R: action' (R needs at least 'R: a : s')");
    ++pos_;
    std::vector<int> rows = expand(stateRef(), S);
    if (isColon(pos_)) {
      ++pos_;
      int next = stateRef();
      if (isColon(pos_)) {
        ++pos_;
        int o = observationRef();
        const size_t rewardAt = pos_;
        double v = number("a reward (a number)");
        noteReward(rewardAt, v);
        for (int a : actions)
          for (int r : rows) setReward(reward_[cell(a, r)], next, o, v);
        return;
      }
      needNumbers(O, "a row of R over observations");
      std::vector<double> row(O);
      for (int o = 0; o < O; ++o)
        row[o] = valueIn("a row of R over observations", static_cast<size_t>(o), static_cast<size_t>(O));
      for (int a : actions)
        for (int r : rows)
          for (int o = 0; o < O; ++o) setReward(reward_[cell(a, r)], next, o, row[o]);
      return;
    }
    // the words are counted before S x O numbers are allocated: 65 536^2
    // overflowed int, and a 115-byte file asked for 32 GiB (audit J)
    const size_t total = static_cast<size_t>(S) * static_cast<size_t>(O);
    const std::string matrixName = "a matrix of R (" + std::to_string(S) + "x" + std::to_string(O) + ")";
    needNumbers(static_cast<double>(total), matrixName);
    std::vector<double> matrix(total);
    for (size_t k = 0; k < total; ++k) matrix[k] = valueIn(matrixName, k, total);
    denseRewards_.push_back(std::move(matrix));
    for (int a : actions)
      for (int r : rows) {
        RewardCell& c = reward_[cell(a, r)];
        c.dense = static_cast<int32_t>(denseRewards_.size() - 1);
        c.overrides.clear();
      }
  }

  static void setReward(RewardCell& c, int next, int o, double v) {
    if (next == kAll && o == kAll) {
      c.base = v;
      c.dense = -1;
      c.overrides.clear();
      return;
    }
    // drop earlier overrides the new one covers
    c.overrides.erase(std::remove_if(c.overrides.begin(), c.overrides.end(),
                                     [&](const Override& x) {
                                       return (next == kAll || next == x.next) && (o == kAll || o == x.obs);
                                     }),
                      c.overrides.end());
    c.overrides.push_back({next, o, v});
  }

  double rewardOf(const RewardCell& c, int next, int o) const {
    for (auto it = c.overrides.rbegin(); it != c.overrides.rend(); ++it)
      if ((it->next == kAll || it->next == next) && (it->obs == kAll || it->obs == o)) return it->value;
    if (c.dense >= 0) return denseRewards_[c.dense][static_cast<size_t>(next) * numObservations() + o];
    return c.base;
  }

  // ---- the end --------------------------------------------------------------
  SourceLocation entryLoc(uint32_t seq) const {
    if (seq == 0) return {src_->name(), 0, 0, 1};
    return loc(entryAt_[seq - 1]);
  }

  void buildTable(Table& t, char kind, int cols, std::vector<SparseMatrix>& out) {
    const int S = numStates(), A = numActions();
    std::sort(t.log.begin(), t.log.end(), [](const Triplet& x, const Triplet& y) {
      if (x.a != y.a) return x.a < y.a;
      if (x.row != y.row) return x.row < y.row;
      if (x.col != y.col) return x.col < y.col;
      return x.seq < y.seq;
    });
    out.assign(A, SparseMatrix(S, cols));
    std::vector<Eigen::Triplet<double>> trips;
    std::vector<double> rowSum;
    size_t i = 0;
    for (int a = 0; a < A; ++a) {
      trips.clear();
      rowSum.assign(S, 0.0);
      while (i < t.log.size() && t.log[i].a == a) {
        size_t j = i;
        while (j + 1 < t.log.size() && t.log[j + 1].a == a && t.log[j + 1].row == t.log[i].row &&
               t.log[j + 1].col == t.log[i].col)
          ++j;
        const Triplet& last = t.log[j];  // the latest assignment of this entry
        if (last.seq >= t.cleared[cell(a, last.row)] && last.value != 0) {
          trips.emplace_back(last.row, last.col, last.value);
          rowSum[last.row] += last.value;
        }
        i = j + 1;
      }
      for (int s = 0; s < S; ++s) {
        double sum = rowSum[s];
        if (std::abs(sum - 1.0) > options_.tolerance) {
          const std::string rowName = kind == 'T' ? "s=" : "s'=";
          std::string msg = std::string(1, kind) + "(a=" + model_.actionNames[a] + ", " + rowName +
                            model_.stateNames[s] + ") ";
          uint32_t seq = t.touched[cell(a, s)];
          if (seq == 0) msg += "is never given: the row sums to 0, not 1";
          else msg += "sums to " + fmtNumber(sum) + ", not 1 (tolerance " + fmtNumber(options_.tolerance) + ")";
          if (sink_.errorCount() < kMaxErrors) sink_.error(entryLoc(seq), msg);
          ++extraErrors_;
        }
      }
      for (auto& tr : trips) {
        double sum = rowSum[tr.row()];
        tr = Eigen::Triplet<double>(tr.row(), tr.col(), sum > 0 ? tr.value() / sum : tr.value());
      }
      out[a].setFromTriplets(trips.begin(), trips.end());
      out[a].makeCompressed();
    }
    std::vector<Triplet>().swap(t.log);
  }

  void finish() {
    if (model_.stateNames.empty()) fail(toks_.size(), "missing 'states:' declaration");
    if (model_.actionNames.empty()) fail(toks_.size(), "missing 'actions:' declaration");
    if (model_.observationNames.empty()) fail(toks_.size(), "missing 'observations:' declaration");
    if (!haveDiscount_) fail(toks_.size(), "missing 'discount:' declaration");
    if (!sawEntry_) initTables(toks_.size());
    const int S = numStates(), A = numActions(), O = numObservations();
    buildTable(trans_, 'T', S, model_.transition);
    buildTable(obs_, 'O', O, model_.observation);
    if (!haveStart_) {
      model_.initialBelief = Vector::Constant(S, 1.0 / S);
    } else {
      double sum = model_.initialBelief.sum();
      if (std::abs(sum - 1.0) > options_.tolerance) {
        if (sink_.errorCount() < kMaxErrors)
          sink_.error(loc(startAt_), "the start distribution sums to " + fmtNumber(sum) + ", not 1 (tolerance " +
                                         fmtNumber(options_.tolerance) + ")");
        ++extraErrors_;
      } else {
        model_.initialBelief /= sum;
      }
    }
    if (sink_.hasErrors()) {
      if (extraErrors_ > sink_.errorCount())
        sink_.note({src_->name(), 0, 0, 1},
                   std::to_string(extraErrors_ - sink_.errorCount()) + " more distribution errors not shown");
      sink_.throwIfErrors();
    }
    // R(s,a) = sum_{s'} T(s,a,s') sum_o O(s',a,o) R(s,a,s',o)
    model_.reward = Eigen::MatrixXd::Zero(S, A);
    for (int a = 0; a < A; ++a) {
      const SparseMatrix& T = model_.transition[a];
      const SparseMatrix& Ob = model_.observation[a];
      for (int s = 0; s < S; ++s) {
        const RewardCell& c = reward_[cell(a, s)];
        if (c.dense < 0 && c.overrides.empty()) {
          model_.reward(s, a) = c.base;
          continue;
        }
        double r = 0;
        for (SparseMatrix::InnerIterator t(T, s); t; ++t) {
          const int next = static_cast<int>(t.col());
          double inner = 0;
          for (SparseMatrix::InnerIterator o(Ob, next); o; ++o)
            inner += o.value() * rewardOf(c, next, static_cast<int>(o.col()));
          r += t.value() * inner;
        }
        model_.reward(s, a) = r;
      }
    }
    // rewards whose values the solvers cannot add (1e308): refused at the
    // largest number written. What counts is R(s,a) as reduced: an entry a
    // later one overwrites, or one on an outcome of probability 0, does not
    // (until 2026-12-25 every entry was checked as written, audit P)
    const double largestReduced = model_.reward.size() > 0 ? model_.reward.cwiseAbs().maxCoeff() : 0.0;
    if (auto problem = valueRangeProblem(std::isfinite(largestReduced) ? largestReduced : HUGE_VAL, model_.discount))
      fail(largestRewardAt_, *problem);
    if (cost_) model_.reward = -model_.reward;
    std::vector<RewardCell>().swap(reward_);
  }

  std::shared_ptr<const SourceBuffer> src_;
  const std::string& text_;
  PomdpReadOptions options_;
  DiagnosticSink sink_;
  std::vector<Token> toks_;
  size_t pos_ = 0;
  int endLine_ = 1, endColumn_ = 1;

  Model model_;
  std::unordered_map<std::string, int> stateIndex_, actionIndex_, observationIndex_;
  bool haveDiscount_ = false, haveValues_ = false, haveStart_ = false, sawEntry_ = false, cost_ = false;
  size_t startAt_ = 0;
  uint32_t seq_ = 0;
  std::vector<size_t> entryAt_;
  Table trans_, obs_;
  std::vector<RewardCell> reward_;
  std::vector<std::vector<double>> denseRewards_;
  double largestReward_ = 0;  // the largest |reward| in the file, at token largestRewardAt_
  size_t largestRewardAt_ = 0;
  size_t extraErrors_ = 0;
};

}  // namespace

Model parsePomdp(const std::string& text, const std::string& sourceName, const PomdpReadOptions& options) {
  auto source = std::make_shared<SourceBuffer>(sourceName, text);
  Parser parser(source, options);
  Model m = parser.parse();
  m.name = modelNameFromPath(sourceName);
  return m;
}

Model readPomdpFile(const std::string& path, const PomdpReadOptions& options) {
  auto source = SourceBuffer::fromFile(path);
  Parser parser(source, options);
  Model m = parser.parse();
  m.name = modelNameFromPath(path);
  return m;
}

}  // namespace semap::pomdp
