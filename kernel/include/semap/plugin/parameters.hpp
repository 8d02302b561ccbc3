#pragma once
/// @file Declared plugin parameters (OMPL declareParam, Fast Downward
/// add_option): type, default, range, help — and the values a run sets.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "semap/core/diagnostics.hpp"

namespace semap {

enum class ParamType { Bool, Int, Real, String, Choice };
std::string toString(ParamType type);

/// A parameter value; Choice parameters hold a std::string.
using ParamValue = std::variant<bool, int64_t, double, std::string>;
/// Renders a value as it would be written in a config file.
std::string toString(const ParamValue& value);

/// What a plugin declares about one parameter.
struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Real;
  ParamValue defaultValue;
  std::optional<double> min;         ///< inclusive, Int and Real only
  std::optional<double> max;         ///< inclusive, Int and Real only
  std::vector<std::string> choices;  ///< Choice only
  std::string help;

  static ParamSpec boolean(std::string name, bool def, std::string help);
  static ParamSpec integer(std::string name, int64_t def, std::optional<double> min, std::optional<double> max, std::string help);
  static ParamSpec real(std::string name, double def, std::optional<double> min, std::optional<double> max, std::string help);
  static ParamSpec string(std::string name, std::string def, std::string help);
  static ParamSpec choice(std::string name, std::string def, std::vector<std::string> choices, std::string help);
};

/// Values of a plugin's parameters after validation: every declared
/// parameter has a value (its default unless set).
class ParamSet {
 public:
  ParamSet() = default;
  /// The defaults of `specs`.
  explicit ParamSet(const std::vector<ParamSpec>& specs);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  void set(const std::string& name, ParamValue value) { values_[name] = std::move(value); }
  /// Typed access; throws Error if absent or of another type (Int reads as Real too).
  bool getBool(const std::string& name) const;
  int64_t getInt(const std::string& name) const;
  double getReal(const std::string& name) const;
  const std::string& getString(const std::string& name) const;
  const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  std::map<std::string, ParamValue> values_;
};

/// Checks `value` against `spec` (type, range, choices), converting Int to Real
/// where the spec wants Real. Returns the error sentence, or nullopt if fine.
std::optional<std::string> checkParam(const ParamSpec& spec, ParamValue& value);

/// Parses a command-line text ("true", "12", "0.5", "sarsop") as a value of
/// spec's type; returns the error sentence on failure.
std::optional<std::string> parseParam(const ParamSpec& spec, const std::string& text, ParamValue& out);
/// A string value as written on a command line (`--set k="v"`): without one
/// pair of enclosing double or single quotes, if it has them.
std::string unquotedValue(const std::string& text);

}  // namespace semap
