#pragma once
/// @file The kernel's one root exception type and its few refinements.

#include <stdexcept>
#include <string>

namespace semap {

/// Root of every exception semap throws on purpose. Catch this at a program
/// boundary; everything else escaping is a bug.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// Bad user input: a file, a config value, a command-line argument.
/// The message names the file (and line:col where there is one).
class InputError : public Error {
 public:
  using Error::Error;
};

/// A plugin could not be loaded, was refused, or threw. The message names the
/// plugin (and its file when loading).
class PluginError : public Error {
 public:
  PluginError(std::string plugin, const std::string& message)
      : Error(plugin.empty() ? message : "plugin '" + plugin + "': " + message),
        plugin_(std::move(plugin)) {}
  /// The plugin's name, or its file when it was refused before its name was known.
  const std::string& plugin() const noexcept { return plugin_; }

 private:
  std::string plugin_;
};

/// A numerical or model problem found while computing (e.g. an observation of
/// probability zero in a belief update).
class ModelError : public Error {
 public:
  using Error::Error;
};

}  // namespace semap
