#pragma once
// The `semap` program's subcommands, one registration function per area
// (cmd_<area>.cpp). A subcommand is registered only when it works.

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace semap::cli {

/// Options given before the subcommand, shared by all of them.
struct GlobalOptions {
  std::string logLevel = "warn";
  int threads = 0;          ///< 0 = all cores, 1 = serial
  uint64_t seed = 0;        ///< root seed; see seedGiven
  bool seedGiven = false;
  std::string seedFrom;     ///< where a seed not given came from, e.g. "the scenario's" (empty: the default)
  std::string configFile;   ///< --config FILE (TOML run config)
  std::vector<std::string> overrides;  ///< --set key=value
  int exitStatus = 0;  ///< what main returns when no error was thrown (`online` stopped by a signal: 128 + it)
};

/// The root seed when --seed is not given.
constexpr uint64_t kDefaultSeed = 1;

/// A finite number > 0. CLI::PositiveNumber lets "nan" through (every
/// comparison with NaN is false) and prints its range as 300 digits.
inline CLI::Validator finitePositive() {
  return CLI::Validator(
      [](std::string& text) {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || !(v > 0))
          return "'" + text + "' is not a finite number > 0";
        return std::string();
      },
      "NUMBER > 0");
}

/// A finite number >= 0 (and <= `most`, where given).
inline CLI::Validator finiteNonNegative(double most = HUGE_VAL) {
  return CLI::Validator(
      [most](std::string& text) {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || !(v >= 0))
          return "'" + text + "' is not a finite number >= 0";
        if (v > most) return "'" + text + "' is more than " + CLI::detail::to_string(most);
        return std::string();
      },
      std::isfinite(most) ? "NUMBER in [0, " + CLI::detail::to_string(most) + "]" : std::string("NUMBER >= 0"));
}

/// A file to read, named on the command line: one that does not exist, is a
/// folder, or that the system refuses to look at (a name too long, a loop of
/// symbolic links: its own reason) is a usage error (exit 2). CLI::ExistingFile
/// said "File does not exist" for all of them.
CLI::Validator inputFile();
/// A count flag (an unsigned option): a whole number from `least` to 2^64 - 1,
/// written as digits (CLI11 would wrap -1 to 2^64 - 1, which turned a guard
/// such as --max-answers off).
CLI::Validator wholeNumber(uint64_t least);

/// Prints "seed: N" to stderr: every run says its root seed.
void announceSeed(const GlobalOptions& options);

void registerPluginCommands(CLI::App& app, GlobalOptions& options);
void registerPomdpCommands(CLI::App& app, GlobalOptions& options);
void registerLogicCommands(CLI::App& app, GlobalOptions& options);
void registerDslCommands(CLI::App& app, GlobalOptions& options);
void registerCompileCommands(CLI::App& app, GlobalOptions& options);
void registerOnlineCommand(CLI::App& app, GlobalOptions& options);
void registerRunCommands(CLI::App& app, GlobalOptions& options);

}  // namespace semap::cli
