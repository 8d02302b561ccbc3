// semap: the command-line front of the kernel.
//
// Exit codes (docs/exit-codes.md): 0 success, 1 bad input (a file, a config
// value), 2 bad usage (command line), 3 plugin refused or failed, 4 internal error.

#include <sys/stat.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "commands.hpp"
#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/core/log.hpp"
#include "semap/core/parallel.hpp"
#include "semap/core/version.hpp"

namespace semap::cli {
CLI::Validator inputFile() {
  return CLI::Validator(
      [](std::string& path) {
        if (path.empty()) return std::string("empty value");
        struct stat st {};
        if (::stat(path.c_str(), &st) != 0) {
          const int why = errno;
          if (why == ENOENT) return "File does not exist: " + path;
          return path + ": " + std::strerror(why);
        }
        if (S_ISDIR(st.st_mode)) return "File is actually a directory: " + path;
        return std::string();
      },
      "FILE");
}

CLI::Validator wholeNumber(uint64_t least) {
  return CLI::Validator(
      [least](std::string& text) {
        const std::string what = "must be a whole number >= " + std::to_string(least);
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return what;
        errno = 0;
        const unsigned long long v = std::strtoull(text.c_str(), nullptr, 10);
        if (errno == ERANGE) return std::string("must be at most 18446744073709551615 (2^64 - 1)");
        return v < least ? what : std::string();
      },
      "");
}

void announceSeed(const GlobalOptions& options) {
  std::cerr << "seed: " << options.seed
            << (options.seedGiven ? ""
                                  : " (" + (options.seedFrom.empty() ? std::string("default") : options.seedFrom) +
                                        "; --seed S to change)")
            << "\n";
}
}  // namespace semap::cli

int main(int argc, char** argv) {
  using namespace semap;
  // a file-size limit (ulimit -f) makes a write fail with EFBIG, which the
  // writers report with the file's name, instead of killing semap mid-file
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"semap: active semantic mapping with probabilistic logic and POMDP-IR"};
  app.set_version_flag("--version", std::string("semap ") + SEMAP_VERSION_STRING);
  app.require_subcommand(1);
  // the global options may also follow the command (`semap run W --seed 2`), as the docs write them
  app.fallthrough();
  cli::GlobalOptions options;
  app.add_option("--log-level", options.logLevel, "trace, debug, info, warn, error or off")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& level) {
            try {
              log::setLevel(level);  // set again once parsed; a bad name is a usage error
            } catch (const InputError& e) {
              return std::string(e.what());
            }
            return std::string();
          },
          "LEVEL"));
  app.add_option("--threads", options.threads, "worker threads (0 = all cores, 1 = serial)")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  auto* seedOption =
      app.add_option("--seed", options.seed,
                     "root random seed, printed in every run (default " + std::to_string(cli::kDefaultSeed) + ")")
          ->check(CLI::Validator(
              [](std::string& text) {  // CLI11 would wrap -1 to 2^64 - 1 and cap 2^70
                const std::string why = cli::wholeNumber(0)(text);
                return why.empty() ? why : "the seed " + why;
              },
              ""));
  app.add_option("--config", options.configFile, "run configuration (TOML)")->check(cli::inputFile());
  app.add_option("--set", options.overrides, "override a config value: key=value (repeatable)");
  app.parse_complete_callback([&] {
    log::setLevel(options.logLevel);
    parallel::setThreads(options.threads);
    options.seedGiven = seedOption->count() > 0;
    // A fixed default: a run without --seed is reproducible too, and says so.
    if (!options.seedGiven) options.seed = cli::kDefaultSeed;
  });

  cli::registerPluginCommands(app, options);
#ifndef SEMAP_CLI_PLUGIN_COMMANDS_ONLY  // a partial kernel build (see kernel/CMakeLists.txt)
  cli::registerPomdpCommands(app, options);
  cli::registerLogicCommands(app, options);
  cli::registerDslCommands(app, options);
  cli::registerCompileCommands(app, options);
  cli::registerRunCommands(app, options);
  cli::registerOnlineCommand(app, options);
#endif

  // `--timeout ""` would leave an optional unset and `--solver ""` pick the
  // default, silently: an empty value is a usage error wherever one is taken
  const CLI::Validator notEmpty(
      [](std::string& text) { return text.empty() ? std::string("empty value") : std::string(); }, "", "not empty");
  std::vector<CLI::App*> apps{&app};
  for (size_t k = 0; k < apps.size(); ++k) {
    for (CLI::Option* option : apps[k]->get_options())
      if (option->get_type_size() != 0) option->check(notEmpty);
    for (CLI::App* sub : apps[k]->get_subcommands({})) apps.push_back(sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (app.get_subcommands().empty() && std::string(e.get_name()) == "RequiredError") {
      // `semap frobnicate`: CLI11 says only "A subcommand is required"
      std::vector<std::string> commands;
      for (const CLI::App* sub : app.get_subcommands({})) commands.push_back(sub->get_name());
      for (int i = 1; i < argc; ++i) {
        const std::string word = argv[i];
        if (word.empty() || word[0] == '-') continue;
        const CLI::Option* before = i > 1 ? app.get_option_no_throw(argv[i - 1]) : nullptr;
        if (before && before->get_type_size() != 0) continue;  // the value of a global option
        const std::string hint = didYouMean(word, commands);
        std::cerr << "semap: unknown command '" << word << "'" << (hint.empty() ? "" : "; " + hint)
                  << " (semap --help lists the commands)\n";
        return 2;
      }
    }
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const PluginError& e) {
    std::cerr << "semap: error: " << e.what() << "\n";
    return 3;
  } catch (const InputError& e) {
    // rendered diagnostics ("file:line:col: error: ...") stand as they are;
    // a bare sentence gets the program's name
    const std::string text = e.what();
    const bool rendered = text.find(": error: ") != std::string::npos;
    std::cerr << (rendered ? "" : "semap: error: ") << text << (!text.empty() && text.back() == '\n' ? "" : "\n");
    return 1;
  } catch (const Error& e) {
    std::cerr << "semap: error: " << e.what() << "\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // a path the system refuses (too long, a loop of links, no permission)
    // given where no check of ours stood: bad input, not a defect
    std::string path = e.path1().string();
    if (path.size() > 80) path = path.substr(0, 77) + "...";
    std::cerr << "semap: error: " << (path.empty() ? std::string() : path + ": ") << e.code().message() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    // a model, program or world too large for this machine: the input's size, not a defect
    std::cerr << "semap: error: out of memory (std::bad_alloc): the input is too large for this machine's memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "semap: internal error: " << e.what() << "\n";
    return 4;
  } catch (...) {  // e.g. a plugin's `throw 42` that escaped a guard: report, never abort
    std::cerr << "semap: internal error: an exception that is not a std::exception\n";
    return 4;
  }
  return options.exitStatus;
}
