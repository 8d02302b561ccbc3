#pragma once
/// @file The run configuration: which plugin of each category a run uses,
/// their parameters, and the general keys of a run. Read from TOML (see
/// docs/run-config.md) plus `--set section.key=value` overrides; every
/// problem is reported with file:line:col and, for names, "did you mean".

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "semap/core/diagnostics.hpp"
#include "semap/plugin/inference.hpp"
#include "semap/plugin/parameters.hpp"
#include "semap/plugin/partitioner.hpp"
#include "semap/plugin/solver.hpp"
#include "semap/pomdp/termination.hpp"

namespace semap {

/// The plugin chosen for one category and the parameter values given for it.
struct PluginSelection {
  std::string name;          ///< plugin name, e.g. "sarsop"
  ParamSet values;           ///< the values given (checked against the plugin's manifest); defaults not filled in
  SourceLocation location;   ///< where `name` was set (file:line:col), or empty for the default
  std::map<std::string, SourceLocation> valueLocations;  ///< where each of `values` was set (file:line:col, --set ...)
};

/// Plugins chosen by a command's own flag (--solver, --backend, --inference,
/// --partitioner), empty = the config's. A flag wins over the config file and
/// over `--set section.name`; when it names another plugin than the file, the
/// file's values for that section's plugin are dropped (they were given for
/// the other plugin) while `--set` values are checked against the flag's.
struct PluginChoices {
  std::string solver;
  std::string inference;
  std::string partitioner;
  std::string inferenceFlag = "--inference";  ///< how diagnostics name the flag (`semap prob` says --backend)
};

/// The general keys of the [solver] section, common to every solver (the
/// termination condition): timeout, precision, max_iterations.
const std::vector<ParamSpec>& solveKeys();
/// The keys of the [run] section: the one table of general run settings.
const std::vector<ParamSpec>& runKeys();

/// A complete, checked run configuration.
struct RunConfig {
  PluginSelection solver{"sarsop", {}, {}, {}};
  PluginSelection inference{"exact", {}, {}, {}};
  PluginSelection partitioner{"rooms", {}, {}, {}};
  ParamSet solve{solveKeys()};  ///< [solver] timeout, precision, max_iterations (defaults filled in)
  ParamSet run{runKeys()};      ///< [run] keys (defaults filled in)
  std::string source;           ///< the file it was read from ("" = defaults and overrides only)

  /// Defaults (sarsop, exact, rooms) with `overrides` ("section.key=value") applied.
  static RunConfig fromOverrides(const std::vector<std::string>& overrides, const PluginChoices& choices = {});

  /// Whether the configuration names a partitioner ([partitioner] name, --set
  /// partitioner.name or a command's --partitioner). When it does not, the
  /// world's own partitions apply and `partitioner` holds the unused default.
  bool partitionerNamed() const { return !partitioner.location.file.empty(); }

  /// The termination condition from [solver] timeout, precision, max_iterations.
  pomdp::Termination termination() const;
  /// [solver] memory in bytes (infinite = no limit): the resident memory past
  /// which solves stop with their best policy (semap::MemoryWatch).
  double memoryLimitBytes() const;

  /// Loads the chosen plugin, guarded, and configures it with the given
  /// values (defaults for the rest). Throws PluginError / InputError.
  std::shared_ptr<Solver> makeSolver() const;
  /// As makeSolver, for the inference backend.
  std::shared_ptr<InferenceBackend> makeInferenceBackend() const;
  /// As makeSolver, for the partitioner.
  std::shared_ptr<Partitioner> makePartitioner() const;

  /// The configuration as TOML, e.g. for run manifests: each plugin's name,
  /// every key of the general tables ([solver] timeout, precision,
  /// max_iterations and [run], defaults included) and the plugin values given.
  /// [partitioner] only when partitionerNamed(), so that the text read back
  /// chooses the same partitions.
  std::string toToml() const;
};

/// Reads `path` (TOML) and applies `overrides`. Throws InputError carrying
/// every diagnostic (file:line:col, the source line, a caret, the hint).
RunConfig loadRunConfig(const std::string& path, const std::vector<std::string>& overrides = {},
                        const PluginChoices& choices = {});
/// As loadRunConfig, from text; `sourceName` is used in diagnostics.
RunConfig parseRunConfig(const std::string& text, const std::string& sourceName,
                         const std::vector<std::string>& overrides = {}, const PluginChoices& choices = {});
/// loadRunConfig(path) when `path` is not empty, else the defaults with the
/// overrides: what a command with --config, --set and plugin flags calls.
RunConfig runConfigFor(const std::string& path, const std::vector<std::string>& overrides,
                       const PluginChoices& choices = {});

}  // namespace semap
