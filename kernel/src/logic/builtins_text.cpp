// The text builtins beyond ISO's atom_codes family (builtins.cpp): sub_atom/5
// and sub_string/5, case conversion, SWI-Prolog's string predicates that
// ProbLog models use (string_concat/3, string_length/2, string_chars/2,
// string_codes/2, string_to_atom/2, split_string/4, term_string/2), and
// format/1,2,3. Text is handled by code points (as atom_length/2 counts),
// so a sub-atom never splits a UTF-8 sequence.

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <string>
#include <vector>

#include "grounder.hpp"
#include "semap/core/text.hpp"

namespace semap::logic {

namespace {

enum T : int {
  tSubAtom = kTextBuiltinBase,
  tSubString,
  tUpcaseAtom,
  tDowncaseAtom,
  tStringUpper,
  tStringLower,
  tStringConcat,
  tStringLength,
  tStringChars,
  tStringCodes,
  tStringToAtom,
  tSplitString,
  tTermString,
  tFormat1,
  tFormat2,
  tFormat3,
};

std::string join(const std::vector<std::string>& cps, size_t from, size_t count) {
  std::string s;
  for (size_t i = from; i < from + count; ++i) s += cps[i];
  return s;
}

std::string caseConverted(std::string s, bool upper) {
  for (char& c : s)  // ASCII letters; other code points are kept as they are
    if (static_cast<unsigned char>(c) < 0x80) c = static_cast<char>(upper ? std::toupper(c) : std::tolower(c));
  return s;
}

}  // namespace

std::vector<std::string> codePoints(const std::string& text) {
  std::vector<std::string> out;
  for (size_t i = 0; i < text.size();) {
    const size_t n = std::max<size_t>(1, utf8SequenceAt(text, i));
    out.push_back(text.substr(i, n));
    i += n;
  }
  return out;
}

int64_t codeOf(const std::string& cp) {
  const auto b = [&](size_t i) { return static_cast<int64_t>(static_cast<unsigned char>(cp[i])); };
  if (cp.size() == 2) return (b(0) & 0x1F) << 6 | (b(1) & 0x3F);
  if (cp.size() == 3) return (b(0) & 0x0F) << 12 | (b(1) & 0x3F) << 6 | (b(2) & 0x3F);
  if (cp.size() == 4) return (b(0) & 0x07) << 18 | (b(1) & 0x3F) << 12 | (b(2) & 0x3F) << 6 | (b(3) & 0x3F);
  return cp.empty() ? 0 : b(0);
}

std::string utf8Encode(int64_t c) {
  std::string out;
  if (c < 0 || c > 0x10FFFF || (c >= 0xD800 && c <= 0xDFFF)) return out;
  if (c < 0x80) {
    out += static_cast<char>(c);
  } else if (c < 0x800) {
    out += static_cast<char>(0xC0 | (c >> 6));
    out += static_cast<char>(0x80 | (c & 0x3F));
  } else if (c < 0x10000) {
    out += static_cast<char>(0xE0 | (c >> 12));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (c & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (c >> 18));
    out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (c & 0x3F));
  }
  return out;
}

std::string Grounder::listText(uint32_t h, const char* who) {
  const uint32_t d = deref(h);
  if (heap_[d].tag == GT && heap_[d].a == st_.nil()) return "";
  return textOf(d, who);
}

const std::vector<std::tuple<const char*, uint32_t, int>>& textBuiltinTable() {
  static const std::vector<std::tuple<const char*, uint32_t, int>> t = {
      {"sub_atom", 5, tSubAtom},
      {"sub_string", 5, tSubString},
      {"upcase_atom", 2, tUpcaseAtom},
      {"downcase_atom", 2, tDowncaseAtom},
      {"string_upper", 2, tStringUpper},
      {"string_lower", 2, tStringLower},
      {"string_concat", 3, tStringConcat},
      {"string_length", 2, tStringLength},
      {"string_chars", 2, tStringChars},
      {"string_codes", 2, tStringCodes},
      {"string_to_atom", 2, tStringToAtom},
      {"split_string", 4, tSplitString},
      {"term_string", 2, tTermString},
      {"format", 1, tFormat1},
      {"format", 2, tFormat2},
      {"format", 3, tFormat3},
  };
  return t;
}

std::string Grounder::formatText(const std::string& format, uint32_t argsTerm, const char* who) {
  std::vector<uint32_t> args;
  if (!listItems(argsTerm, args)) args = {argsTerm};  // format("~w", x) is format("~w", [x])
  size_t next = 0;
  auto take = [&](char directive) {
    if (next >= args.size())
      fail("FormatError",
           std::string(who) + ": not enough arguments for the directive ~" + directive + " in '" + format + "'");
    return args[next++];
  };
  std::string out;
  for (size_t i = 0; i < format.size(); ++i) {
    if (format[i] != '~') {
      out += format[i];
      continue;
    }
    if (++i == format.size()) fail("FormatError", std::string(who) + ": '" + format + "' ends in a lone ~");
    int count = -1;  // the numeric argument of ~Nf, ~Nn, ...
    if (format[i] == '*') {
      const Num n = eval(take('*'));
      if (!n.isInt || n.i < 0) fail("FormatError", std::string(who) + ": ~* needs a non-negative integer");
      count = static_cast<int>(std::min<int64_t>(n.i, 1000));
      if (++i == format.size()) fail("FormatError", std::string(who) + ": '" + format + "' ends in ~*");
    } else if (std::isdigit(static_cast<unsigned char>(format[i]))) {
      count = 0;
      while (i < format.size() && std::isdigit(static_cast<unsigned char>(format[i])))
        count = std::min(count * 10 + (format[i++] - '0'), 1000);
      if (i == format.size()) fail("FormatError", std::string(who) + ": '" + format + "' ends in a numeric argument");
    }
    const char d = format[i];
    switch (d) {
      case '~':
        out += '~';
        break;
      case 'n':
        out.append(static_cast<size_t>(count < 0 ? 1 : count), '\n');
        break;
      case 'w':
      case 'p':  // unquoted, as SWI-Prolog's ~w and ~p
        out += showText(take(d));
        break;
      case 'q':
        out += show(take(d));
        break;
      case 'a':
        out += textOf(take(d), who);
        break;
      case 's':
        out += textOf(take(d), who);
        break;
      case 'd':
      case 'D': {
        // ~Nd: a decimal point N digits from the right; ~D: groups of three digits
        const Num n = eval(take(d));
        if (!n.isInt) fail("FormatError", std::string(who) + ": ~" + std::string(1, d) + " needs an integer");
        std::string digits = std::to_string(n.i < 0 ? 0 - static_cast<uint64_t>(n.i) : static_cast<uint64_t>(n.i));
        const size_t decimals = count < 0 ? 0 : static_cast<size_t>(count);
        if (digits.size() <= decimals) digits.insert(0, decimals + 1 - digits.size(), '0');
        std::string whole = digits.substr(0, digits.size() - decimals);
        if (d == 'D')
          for (size_t at = whole.size(); at > 3; at -= 3) whole.insert(at - 3, ",");
        out += (n.i < 0 ? "-" : "") + whole + (decimals ? "." + digits.substr(digits.size() - decimals) : "");
        break;
      }
      case 'e':
      case 'f':
      case 'g': {
        const Num n = eval(take(d));
        const char spec[] = {'%', '.', '*', d, '\0'};
        char buf[1200];
        std::snprintf(buf, sizeof buf, spec, count < 0 ? 6 : count, n.value());
        out += buf;
        break;
      }
      default:
        fail("FormatError", std::string(who) + ": the directive ~" + std::string(1, d) + " in '" + format +
                                "' is not supported (~w ~p ~q ~a ~s ~d ~D ~e ~f ~g ~n ~~ are)");
    }
  }
  if (next < args.size())
    fail("FormatError",
         std::string(who) + ": " + std::to_string(args.size() - next) + " argument(s) left over by '" + format + "'");
  return out;
}

int Grounder::callTextBuiltin(uint32_t h, int id, const Goal& g) {
  auto A = [&](uint32_t i) { return argOf(h, i); };
  const Mark m = mark();
  const int32_t next = g.next;
  const bool strings = id == tSubString || id == tStringUpper || id == tStringLower || id == tStringConcat;
  auto text = [&](const std::string& s) { return strings ? st_.string(s) : st_.atom(s); };
  auto bound = [&](uint32_t x) { return heap_[deref(x)].tag != REF; };
  switch (id) {
    case tSubAtom:
    case tSubString: {
      // sub_atom(+Atom, ?Before, ?Length, ?After, ?Sub): every way, or the
      // ones the bound arguments allow
      const char* who = id == tSubAtom ? "sub_atom/5" : "sub_string/5";
      const std::vector<std::string> cps = codePoints(textOf(A(0), who));
      const auto n = static_cast<int64_t>(cps.size());
      auto intArg = [&](uint32_t i, int64_t& v) {
        if (!bound(A(i))) return false;
        const Num x = eval(A(i));
        if (!x.isInt)
          fail("TypeError", std::string(who) + ": argument " + std::to_string(i + 1) + " is not an integer");
        v = x.i;
        return true;
      };
      int64_t b = 0, l = 0, a = 0;
      const bool hasB = intArg(1, b), hasL = intArg(2, l), hasA = intArg(3, a);
      if (bound(A(4))) {  // a known sub-atom: its occurrences
        const std::vector<std::string> sub = codePoints(textOf(A(4), who));
        const auto k = static_cast<int64_t>(sub.size());
        for (int64_t from = 0; from + k <= n; ++from) {
          if ((hasB && from != b) || (hasL && k != l) || (hasA && n - from - k != a)) continue;
          if (join(cps, static_cast<size_t>(from), static_cast<size_t>(k)) != join(sub, 0, sub.size())) continue;
          const Mark mm = mark();
          const bool ok = unifyGT(A(1), st_.integer(from)) && unifyGT(A(2), st_.integer(k)) &&
                          unifyGT(A(3), st_.integer(n - from - k));
          const int r = ok ? solve(next) : -1;
          undo(mm);
          if (r != -1) return r;
        }
        return -1;
      }
      for (int64_t from = 0; from <= n; ++from) {
        if (hasB && from != b) continue;
        for (int64_t len = 0; from + len <= n; ++len) {
          if ((hasL && len != l) || (hasA && n - from - len != a)) continue;
          const Mark mm = mark();
          const bool ok = unifyGT(A(1), st_.integer(from)) && unifyGT(A(2), st_.integer(len)) &&
                          unifyGT(A(3), st_.integer(n - from - len)) &&
                          unifyGT(A(4), text(join(cps, static_cast<size_t>(from), static_cast<size_t>(len))));
          const int r = ok ? solve(next) : -1;
          undo(mm);
          if (r != -1) return r;
        }
      }
      return -1;
    }
    case tUpcaseAtom:
    case tDowncaseAtom:
    case tStringUpper:
    case tStringLower: {
      const bool upper = id == tUpcaseAtom || id == tStringUpper;
      static const char* const names[] = {"upcase_atom/2", "downcase_atom/2", "string_upper/2", "string_lower/2"};
      return proceed(unifyGT(A(1), text(caseConverted(textOf(A(0), names[id - tUpcaseAtom]), upper))), next, m);
    }
    case tStringConcat: {
      if (bound(A(0)) && bound(A(1)))
        return proceed(unifyGT(A(2), st_.string(textOf(A(0), "string_concat/3") + textOf(A(1), "string_concat/3"))),
                       next, m);
      const std::vector<std::string> cps = codePoints(textOf(A(2), "string_concat/3"));
      for (size_t i = 0; i <= cps.size(); ++i) {
        const Mark mm = mark();
        const bool ok =
            unifyGT(A(0), st_.string(join(cps, 0, i))) && unifyGT(A(1), st_.string(join(cps, i, cps.size() - i)));
        const int r = ok ? solve(next) : -1;
        undo(mm);
        if (r != -1) return r;
      }
      return -1;
    }
    case tStringLength:
      return proceed(
          unifyGT(A(1), st_.integer(static_cast<int64_t>(codePoints(listText(A(0), "string_length/2")).size()))), next,
          m);
    case tStringChars:
    case tStringCodes: {
      if (bound(A(0))) {
        std::vector<uint32_t> items;
        for (const std::string& cp :
             codePoints(listText(A(0), id == tStringChars ? "string_chars/2" : "string_codes/2")))
          items.push_back(newGT(id == tStringChars ? st_.atom(cp) : st_.integer(codeOf(cp))));
        return proceed(unify(A(1), makeList(items)), next, m);
      }
      return proceed(
          unifyGT(A(0), st_.string(listText(A(1), id == tStringChars ? "string_chars/2" : "string_codes/2"))), next, m);
    }
    case tStringToAtom:
      if (bound(A(0))) return proceed(unifyGT(A(1), st_.atom(listText(A(0), "string_to_atom/2"))), next, m);
      return proceed(unifyGT(A(0), st_.string(listText(A(1), "string_to_atom/2"))), next, m);
    case tSplitString: {
      // split_string(+String, +SepChars, +PadChars, -SubStrings), as SWI-Prolog
      const std::vector<std::string> cps = codePoints(textOf(A(0), "split_string/4"));
      const std::vector<std::string> seps = codePoints(textOf(A(1), "split_string/4"));
      const std::vector<std::string> pads = codePoints(textOf(A(2), "split_string/4"));
      auto in = [](const std::vector<std::string>& set, const std::string& cp) {
        return std::find(set.begin(), set.end(), cp) != set.end();
      };
      // SWI-Prolog: the pad characters are stripped from the whole string,
      // then it is split at each separator, then each field is stripped
      size_t lo0 = 0, hi0 = cps.size();
      while (lo0 < hi0 && in(pads, cps[lo0])) ++lo0;
      while (hi0 > lo0 && in(pads, cps[hi0 - 1])) --hi0;
      std::vector<std::vector<std::string>> fields(1);
      for (size_t c = lo0; c < hi0; ++c) {
        const std::string& cp = cps[c];
        if (in(seps, cp))
          fields.emplace_back();
        else
          fields.back().push_back(cp);
      }
      std::vector<uint32_t> items;
      for (const auto& f : fields) {
        size_t lo = 0, hi = f.size();
        while (lo < hi && in(pads, f[lo])) ++lo;
        while (hi > lo && in(pads, f[hi - 1])) --hi;
        items.push_back(newGT(st_.string(join(f, lo, hi - lo))));
      }
      return proceed(unify(A(3), makeList(items)), next, m);
    }
    case tTermString: {
      if (bound(A(0))) return proceed(unifyGT(A(1), st_.string(st_.readable(toTerm(A(0))))), next, m);
      return termFromText(A(0), textOf(A(1), "term_string/2"), next, m);
    }
    case tFormat1:
    case tFormat2: {
      const std::string s = formatText(textOf(A(0), "format/2"), id == tFormat1 ? newGT(st_.nil()) : A(1), "format/2");
      std::fprintf(stderr, "%s", s.c_str());  // as write/1: stdout carries the answers
      return solve(next);
    }
    case tFormat3: {
      // format(atom(A) | string(S) | codes(C) | chars(C) | a stream alias, Format, Args)
      const std::string s = formatText(textOf(A(1), "format/3"), A(2), "format/3");
      const uint32_t sink = deref(A(0));
      SymbolId name;
      uint32_t arity;
      if (isCallable(sink, name, arity) && arity == 1) {
        const std::string kind = st_.symbolName(name);
        if (kind == "atom") return proceed(unifyGT(argOf(sink, 0), st_.atom(s)), next, m);
        if (kind == "string") return proceed(unifyGT(argOf(sink, 0), st_.string(s)), next, m);
        if (kind == "codes" || kind == "chars") {
          std::vector<uint32_t> items;
          for (const std::string& cp : codePoints(s))
            items.push_back(newGT(kind == "chars" ? st_.atom(cp) : st_.integer(codeOf(cp))));
          return proceed(unify(argOf(sink, 0), makeList(items)), next, m);
        }
      }
      if (isCallable(sink, name, arity) && arity == 0 &&
          (st_.symbolName(name) == "user_error" || st_.symbolName(name) == "user_output")) {
        std::fprintf(stderr, "%s", s.c_str());
        return solve(next);
      }
      fail("DomainError",
           "format/3: the output must be atom(A), string(S), codes(C), chars(C), user_error or "
           "user_output, not " +
               show(sink));
    }
    default:
      break;
  }
  fail("GroundingError", "text builtin " + std::to_string(id) + " is not implemented");
}

}  // namespace semap::logic
