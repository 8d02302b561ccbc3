#pragma once
/// @file The base of every plugin: what it is, what it can do, and its
/// declared parameters.

#include <string>
#include <vector>

#include "semap/plugin/parameters.hpp"

/// Kernel classes whose type_info crosses the plugin boundary (dynamic_cast,
/// exceptions): always visible, even in plugins built with -fvisibility=hidden.
#define SEMAP_VISIBLE __attribute__((visibility("default")))

namespace semap {

/// The three plugin categories the kernel defines.
enum class Category { Solver, Inference, Partitioner };
/// "solver", "inference", "partitioner".
std::string toString(Category category);
/// Parses the above; throws InputError with a "did you mean" otherwise.
Category parseCategory(const std::string& text);

/// What a plugin can do, declared rather than probed.
struct Capabilities {
  bool anytime = false;             ///< solver: can be stopped at any time with a usable result
  bool upperBound = false;          ///< solver: reports an upper bound on the value
  bool informationRewards = false;  ///< solver: exploits factored IR actions
  bool exact = false;               ///< inference: answers are exact
  bool evidence = false;            ///< inference: supports evidence
  bool incremental = false;         ///< inference: changes probabilities without re-preparing
  bool deterministic = true;        ///< same input and seed give the same output
  bool parallel = false;            ///< uses the kernel's TBB arena
};

/// Descriptive information, as shown by `semap plugins`.
struct PluginInfo {
  std::string name;
  Category category = Category::Solver;
  std::string version;
  std::string summary;
};

/// Base of all plugins. Only the category interfaces' main operations are
/// pure; everything here has a sensible default.
class SEMAP_VISIBLE Plugin {
 public:
  /// Defined in libsemap (the key function): the vtable and type_info of
  /// Plugin live in the kernel only.
  virtual ~Plugin();
  /// Name, category, version, summary (the descriptor's values).
  virtual PluginInfo info() const = 0;
  virtual Capabilities capabilities() const { return {}; }
  /// The parameters this plugin accepts.
  virtual std::vector<ParamSpec> parameters() const { return {}; }
  /// Receives validated values for every declared parameter (defaults filled
  /// in). Called once before use; a combination of values it refuses is an
  /// InputError (exit 1, shown with the plugin's name), never a plain Error
  /// (which the kernel takes for the plugin's bug, exit 3).
  virtual void configure(const ParamSet& params) { params_ = params; }
  /// The values configure() received.
  const ParamSet& params() const { return params_; }

 protected:
  ParamSet params_;
};

}  // namespace semap
