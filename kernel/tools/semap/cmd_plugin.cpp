// `semap plugins`: what is installed, from the manifests (nothing is loaded
// unless --check asks for it); `semap config`: the effective run config.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "semap/core/error.hpp"
#include "semap/core/log.hpp"
#include "semap/plugin/config.hpp"
#include "semap/plugin/loader.hpp"

namespace semap::cli {
namespace {

namespace fs = std::filesystem;

std::string capabilityList(const Capabilities& c, Category category) {
  std::vector<std::string> names;
  if (category == Category::Solver) {
    if (c.anytime) names.push_back("anytime");
    if (c.upperBound) names.push_back("upper-bound");
    if (c.informationRewards) names.push_back("information-rewards");
  }
  if (category == Category::Inference) {
    if (c.exact) names.push_back("exact");
    if (c.evidence) names.push_back("evidence");
    if (c.incremental) names.push_back("incremental");
  }
  names.push_back(c.deterministic ? "deterministic" : "randomised");
  if (c.parallel) names.push_back("parallel");
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::string rangeOf(const ParamSpec& p) {
  if (p.type == ParamType::Choice) {
    std::string s = "{";
    for (size_t i = 0; i < p.choices.size(); ++i) s += (i ? ", " : "") + p.choices[i];
    return s + "}";
  }
  if (!p.min && !p.max) return "";
  auto bound = [](const std::optional<double>& b, const char* none) {
    if (!b) return std::string(none);
    std::ostringstream ss;
    ss << *b;
    return ss.str();
  };
  return "[" + bound(p.min, "-inf") + ", " + bound(p.max, "inf") + "]";
}

void printPlugin(std::ostream& out, const PluginManifest& m, const std::string& status,
                 const std::vector<PluginManifest>& shadowed) {
  out << toString(m.category) << " " << m.name << " " << m.version << "  " << m.summary << "\n";
  out << "  library:      " << m.library.string() << "\n";
  for (const auto& other : shadowed)
    if (other.category == m.category && other.name == m.name)
      out << "  shadows:      " << other.library.string() << " (later on the search path, not used)\n";
  if (!status.empty()) out << "  load check:   " << status << "\n";
  out << "  capabilities: " << capabilityList(m.capabilities, m.category) << "\n";
  if (m.parameters.empty()) {
    out << "  parameters:   none\n";
  } else {
    out << "  parameters:\n";
    size_t nameWidth = 0, typeWidth = 0, defWidth = 0, rangeWidth = 0;
    for (const auto& p : m.parameters) {
      nameWidth = std::max(nameWidth, p.name.size());
      typeWidth = std::max(typeWidth, toString(p.type).size());
      defWidth = std::max(defWidth, toString(p.defaultValue).size());
      rangeWidth = std::max(rangeWidth, rangeOf(p).size());
    }
    for (const auto& p : m.parameters) {
      out << "    " << std::left << std::setw(static_cast<int>(nameWidth)) << p.name << "  "
          << std::setw(static_cast<int>(typeWidth)) << toString(p.type) << "  default "
          << std::setw(static_cast<int>(defWidth)) << toString(p.defaultValue) << "  "
          << std::setw(static_cast<int>(rangeWidth)) << rangeOf(p) << "  " << p.help << "\n";
    }
  }
}

/// Loads the plugin to check that the kernel accepts it and that its manifest
/// says what the library declares; "ok (loaded)" or why not.
std::string loadCheck(const PluginManifest& m) {
  try {
    const std::string note = verifyPlugin(m);
    return note.empty() ? "ok (loaded)" : "ok (loaded; note: " + note + ")";
  } catch (const std::exception& e) {
    return std::string("refused: ") + e.what();
  } catch (...) {
    return "refused: " + m.library.string() + ": loading it threw an exception that is not a std::exception";
  }
}

/// A problem of the scan, under --check: a library without a manifest is
/// loaded, so the loader says why it is not usable.
std::string checkProblem(const PluginProblem& problem) {
  if (problem.file.extension() != ".so") return problem.message;
  fs::path manifest = problem.file;
  manifest.replace_extension(".json");
  if (fs::exists(manifest)) return problem.message;
  try {
    PluginManifest m = describePluginFile(problem.file);
    return problem.message + "; the library itself loads (" + toString(m.category) + " plugin '" + m.name +
           "'): run semap-manifest on it";
  } catch (const std::exception& e) {
    return problem.message + "; loading it: " + e.what();
  } catch (...) {
    return problem.message + "; loading it threw an exception that is not a std::exception";
  }
}

}  // namespace

void registerPluginCommands(CLI::App& app, GlobalOptions& options) {
  auto* plugins = app.add_subcommand("plugins", "list the plugins found (from their manifests, without loading them)");
  struct Flags {
    std::string category;
    bool asJson = false, check = false, showPath = false;
  };
  auto flags = std::make_shared<Flags>();
  plugins->add_option("--category", flags->category, "only this category: solver, inference or partitioner")
      ->check(CLI::Validator(
          [](std::string& text) {  // a value outside a flag's choices is a usage error (exit 2)
            try {
              (void)parseCategory(text);
              return std::string();
            } catch (const InputError& e) {
              return std::string(e.what());
            }
          },
          "CATEGORY"));
  plugins->add_flag("--json", flags->asJson, "print the manifests as one JSON array");
  plugins->add_flag("--check", flags->check, "also load every plugin and report whether the kernel accepts it");
  plugins->add_flag("--path", flags->showPath, "print the plugin search path first");
  plugins->callback([flags] {
    const std::string& category = flags->category;
    const bool asJson = flags->asJson, check = flags->check, showPath = flags->showPath;
    std::optional<Category> only;
    if (!category.empty()) only = parseCategory(category);
    auto searchPath = pluginSearchPath();
    PluginScan scan = scanPluginFolders(searchPath);
    std::vector<PluginManifest> found;
    for (auto& m : scan.plugins)
      if (!only || m.category == *only) found.push_back(std::move(m));
    // Files that make no plugin entry: a warning when listing; under --check a
    // failure, since what is there cannot be checked (the category of a
    // library without a manifest is unknown, so --category does not hide it).
    for (const auto& problem : pluginPathProblems()) log::warn("{}", problem);
    for (const auto& problem : scan.problems) log::warn("{}", check ? checkProblem(problem) : problem.message);
    bool anyRefused = check && !scan.problems.empty();
    std::vector<std::string> status(found.size());
    if (check)
      for (size_t i = 0; i < found.size(); ++i) {
        status[i] = loadCheck(found[i]);
        if (status[i].rfind("ok", 0) != 0) anyRefused = true;
      }
    if (asJson) {
      nlohmann::json all = nlohmann::json::array();
      for (size_t i = 0; i < found.size(); ++i) {
        nlohmann::json j = nlohmann::json::parse(manifestToJson(found[i]));
        j["library"] = found[i].library.string();
        if (check) j["load_check"] = status[i];
        all.push_back(j);
      }
      std::cout << all.dump(2) << "\n";
    } else {
      if (showPath) {
        std::cout << "plugin search path:\n";
        for (const auto& d : searchPath) std::cout << "  " << d.string() << "\n";
        std::cout << "\n";
      }
      if (found.empty()) {
        std::cout << "no " << (only ? toString(*only) + " " : std::string()) << "plugins found on the search path:";
        for (const auto& d : searchPath) std::cout << " " << d.string();
        std::cout << "\n(set SEMAP_PLUGIN_PATH to add folders)\n";
      }
      for (size_t i = 0; i < found.size(); ++i) {
        if (i) std::cout << "\n";
        printPlugin(std::cout, found[i], status[i], scan.shadowed);
      }
    }
    if (anyRefused)
      throw PluginError("",
                        "some plugins were refused or could not be checked (see 'load check' and the warnings above)");
  });

  auto* config = app.add_subcommand("config", "check the run configuration (--config FILE, --set ...) and print it as TOML");
  config->callback([&options] {
    RunConfig c = runConfigFor(options.configFile, options.overrides);
    std::cout << c.toToml();
  });
}

}  // namespace semap::cli
