#pragma once
/// @file The kernel's one root exception type and its few refinements.

#include <stdexcept>
#include <string>

/// Error types are thrown across the plugin boundary: keep them visible.
#define SEMAP_ERROR_VISIBLE __attribute__((visibility("default")))

namespace semap {

/// Root of every exception semap throws on purpose. Catch this at a program
/// boundary; everything else escaping is a bug.
class SEMAP_ERROR_VISIBLE Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  /// Defined in libsemap (the key function), so the vtable and type_info of
  /// every semap error live in the kernel only, even for plugins built with
  /// hidden visibility.
  ~Error() override;
};

/// Bad user input: a file, a config value, a command-line argument.
/// The message names the file (and line:col where there is one).
class SEMAP_ERROR_VISIBLE InputError : public Error {
 public:
  using Error::Error;
  ~InputError() override;
};

/// A plugin could not be loaded, was refused, or threw. The message names the
/// plugin (and its file when loading).
class SEMAP_ERROR_VISIBLE PluginError : public Error {
 public:
  PluginError(std::string plugin, const std::string& message)
      : Error(plugin.empty() ? message : "plugin '" + plugin + "': " + message),
        plugin_(std::move(plugin)) {}
  ~PluginError() override;
  /// A PluginError whose message is `message` exactly (no prefix added), e.g.
  /// to re-throw a copy of one caught at the plugin boundary.
  static PluginError withMessage(std::string plugin, const std::string& message) {
    PluginError e(std::move(plugin), message, 0);
    return e;
  }
  /// The plugin's name, or its file when it was refused before its name was known.
  const std::string& plugin() const noexcept { return plugin_; }

 private:
  PluginError(std::string plugin, const std::string& message, int) : Error(message), plugin_(std::move(plugin)) {}
  std::string plugin_;
};

/// A numerical or model problem found while computing (e.g. an observation of
/// probability zero in a belief update).
class SEMAP_ERROR_VISIBLE ModelError : public Error {
 public:
  using Error::Error;
  ~ModelError() override;
};

/// An approximate computation that could not reach the precision it was asked
/// for (e.g. a sampling backend whose effective sample size stays below its
/// `min_ess`). The model is not at fault: more computation, or an exact
/// method, would answer. Callers that can do without the answer (the
/// coordinator's global update) catch this one apart from other ModelErrors.
class SEMAP_ERROR_VISIBLE PrecisionError : public ModelError {
 public:
  using ModelError::ModelError;
  ~PrecisionError() override;
};

/// The evidence has probability 0: it contradicts itself or the program
/// (ProbLog2's InconsistentEvidenceError). Inference backends throw it so
/// that a caller can say where the evidence is written; one that throws a
/// plain ModelError instead is still understood, with less to say.
class SEMAP_ERROR_VISIBLE ImpossibleEvidence : public ModelError {
 public:
  using ModelError::ModelError;
  ~ImpossibleEvidence() override;
};

/// Work stopped by its caller's limit (a time limit, a cancel flag) before it
/// had any result to return, e.g. a solver's set-up on a very large model.
/// Meant to be caught by the code that set the limit (a solver returns its
/// fallback policy); one that escapes a plugin call is the plugin's bug.
class SEMAP_ERROR_VISIBLE Interrupted : public Error {
 public:
  using Error::Error;
  ~Interrupted() override;
};

}  // namespace semap
