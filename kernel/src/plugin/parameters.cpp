#include "semap/plugin/parameters.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>

#include "semap/core/error.hpp"

namespace semap {

std::string toString(ParamType type) {
  switch (type) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Real: return "real";
    case ParamType::String: return "string";
    case ParamType::Choice: return "choice";
  }
  return "unknown";
}

namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string formatReal(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  std::string s = fmt::format("{}", v);
  // keep a real looking like a real in a config file ("5" would read back as an int)
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string formatBound(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

/// What a value is, in words, for messages.
std::string describe(const ParamValue& value) {
  switch (value.index()) {
    case 0: return "the boolean " + toString(value);
    case 1: return "the integer " + toString(value);
    case 2: return "the real number " + toString(value);
    default: return "the string " + toString(value);
  }
}

std::string expected(ParamType type) {
  switch (type) {
    case ParamType::Bool: return "a boolean (true or false)";
    case ParamType::Int: return "an integer";
    case ParamType::Real: return "a real number";
    case ParamType::String: return "a string";
    case ParamType::Choice: return "one of a fixed set of names";
  }
  return "a value";
}

std::string rangeText(const ParamSpec& spec) {
  return "[" + (spec.min ? formatBound(*spec.min) : std::string("-inf")) + ", " +
         (spec.max ? formatBound(*spec.max) : std::string("inf")) + "]";
}

std::string choicesText(const std::vector<std::string>& choices) {
  std::string s;
  for (size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
  return s;
}

}  // namespace

std::string toString(const ParamValue& value) {
  switch (value.index()) {
    case 0: return std::get<bool>(value) ? "true" : "false";
    case 1: return std::to_string(std::get<int64_t>(value));
    case 2: return formatReal(std::get<double>(value));
    default: return quote(std::get<std::string>(value));
  }
}

ParamSpec ParamSpec::boolean(std::string name, bool def, std::string help) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::Bool;
  s.defaultValue = def;
  s.help = std::move(help);
  return s;
}

ParamSpec ParamSpec::integer(std::string name, int64_t def, std::optional<double> min, std::optional<double> max,
                             std::string help) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::Int;
  s.defaultValue = def;
  s.min = min;
  s.max = max;
  s.help = std::move(help);
  return s;
}

ParamSpec ParamSpec::real(std::string name, double def, std::optional<double> min, std::optional<double> max,
                          std::string help) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::Real;
  s.defaultValue = def;
  s.min = min;
  s.max = max;
  s.help = std::move(help);
  return s;
}

ParamSpec ParamSpec::string(std::string name, std::string def, std::string help) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::String;
  s.defaultValue = std::move(def);
  s.help = std::move(help);
  return s;
}

ParamSpec ParamSpec::choice(std::string name, std::string def, std::vector<std::string> choices, std::string help) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::Choice;
  s.defaultValue = std::move(def);
  s.choices = std::move(choices);
  s.help = std::move(help);
  return s;
}

ParamSet::ParamSet(const std::vector<ParamSpec>& specs) {
  for (const auto& s : specs) values_[s.name] = s.defaultValue;
}

namespace {
const ParamValue& lookup(const std::map<std::string, ParamValue>& values, const std::string& name) {
  auto it = values.find(name);
  if (it == values.end()) {
    std::vector<std::string> names;
    for (const auto& kv : values) names.push_back(kv.first);
    std::string hint = didYouMean(name, names);
    // a ParamSet holds every declared parameter (defaults filled in): a name
    // it lacks is one the code reads without declaring it, a typo most often
    std::string declared;
    for (const auto& n : names) declared += (declared.empty() ? "" : ", ") + n;
    throw Error("parameter '" + name + "' is not declared (declared: " + (declared.empty() ? "none" : declared) + ")" +
                (hint.empty() ? "" : "; " + hint));
  }
  return it->second;
}
[[noreturn]] void wrongType(const std::string& name, const ParamValue& v, const char* wanted) {
  throw Error("parameter '" + name + "' holds " + describe(v) + ", not " + wanted);
}
}  // namespace

bool ParamSet::getBool(const std::string& name) const {
  const auto& v = lookup(values_, name);
  if (auto p = std::get_if<bool>(&v)) return *p;
  wrongType(name, v, "a boolean");
}

int64_t ParamSet::getInt(const std::string& name) const {
  const auto& v = lookup(values_, name);
  if (auto p = std::get_if<int64_t>(&v)) return *p;
  wrongType(name, v, "an integer");
}

double ParamSet::getReal(const std::string& name) const {
  const auto& v = lookup(values_, name);
  if (auto p = std::get_if<double>(&v)) return *p;
  if (auto p = std::get_if<int64_t>(&v)) return static_cast<double>(*p);
  wrongType(name, v, "a real number");
}

const std::string& ParamSet::getString(const std::string& name) const {
  const auto& v = lookup(values_, name);
  if (auto p = std::get_if<std::string>(&v)) return *p;
  wrongType(name, v, "a string");
}

std::optional<std::string> checkParam(const ParamSpec& spec, ParamValue& value) {
  const std::string who = "parameter '" + spec.name + "'";
  switch (spec.type) {
    case ParamType::Bool:
      if (!std::holds_alternative<bool>(value)) return who + " expects " + expected(spec.type) + ", got " + describe(value);
      return std::nullopt;
    case ParamType::String:
      if (!std::holds_alternative<std::string>(value))
        return who + " expects " + expected(spec.type) + ", got " + describe(value);
      return std::nullopt;
    case ParamType::Choice: {
      auto p = std::get_if<std::string>(&value);
      if (!p) return who + " expects one of " + choicesText(spec.choices) + ", got " + describe(value);
      if (std::find(spec.choices.begin(), spec.choices.end(), *p) == spec.choices.end()) {
        std::string hint = didYouMean(*p, spec.choices);
        return who + " must be one of " + choicesText(spec.choices) + ", got " + quote(*p) +
               (hint.empty() ? "" : "; " + hint);
      }
      return std::nullopt;
    }
    case ParamType::Int: {
      auto p = std::get_if<int64_t>(&value);
      if (!p) return who + " expects " + expected(spec.type) + ", got " + describe(value);
      double v = static_cast<double>(*p);
      if ((spec.min && v < *spec.min) || (spec.max && v > *spec.max))
        return who + " = " + toString(value) + " is out of range " + rangeText(spec);
      return std::nullopt;
    }
    case ParamType::Real: {
      if (auto i = std::get_if<int64_t>(&value)) value = static_cast<double>(*i);
      auto p = std::get_if<double>(&value);
      if (!p) return who + " expects " + expected(spec.type) + ", got " + describe(value);
      if (std::isnan(*p)) return who + " must be a number, got nan";
      if ((spec.min && *p < *spec.min) || (spec.max && *p > *spec.max))
        return who + " = " + toString(value) + " is out of range " + rangeText(spec);
      return std::nullopt;
    }
  }
  return who + " has an unknown type";
}

std::string unquotedValue(const std::string& text) {
  const bool quoted = text.size() >= 2 &&
                      ((text.front() == '"' && text.back() == '"') || (text.front() == '\'' && text.back() == '\''));
  return quoted ? text.substr(1, text.size() - 2) : text;
}

std::optional<std::string> parseParam(const ParamSpec& spec, const std::string& text, ParamValue& out) {
  const std::string who = "parameter '" + spec.name + "'";
  switch (spec.type) {
    case ParamType::Bool: {
      std::string t = text;
      std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (t == "true" || t == "1" || t == "yes" || t == "on") out = true;
      else if (t == "false" || t == "0" || t == "no" || t == "off") out = false;
      else return who + " expects " + expected(spec.type) + ", got '" + text + "'";
      break;
    }
    case ParamType::Int: {
      int64_t v = 0;
      const char* first = text.data();
      const char* last = text.data() + text.size();
      if (first != last && *first == '+') ++first;
      auto r = std::from_chars(first, last, v);
      if (r.ec == std::errc::result_out_of_range) return who + " = " + text + " does not fit a 64-bit integer";
      if (text.empty() || r.ec != std::errc() || r.ptr != last)
        return who + " expects " + expected(spec.type) + ", got '" + text + "'";
      out = v;
      break;
    }
    case ParamType::Real: {
      if (text.empty()) return who + " expects " + expected(spec.type) + ", got ''";
      char* end = nullptr;
      errno = 0;
      double v = std::strtod(text.c_str(), &end);
      if (end != text.c_str() + text.size()) return who + " expects " + expected(spec.type) + ", got '" + text + "'";
      if (errno == ERANGE && std::isinf(v)) return who + " = " + text + " overflows a double";
      out = v;
      break;
    }
    case ParamType::String:
    case ParamType::Choice:
      out = unquotedValue(text);
      break;
  }
  return checkParam(spec, out);
}

}  // namespace semap
