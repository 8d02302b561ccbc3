#pragma once
/// @file Finding, checking and loading plugins (Boost.DLL), and handing out
/// instances that keep their library loaded.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "semap/plugin/inference.hpp"
#include "semap/plugin/partitioner.hpp"
#include "semap/plugin/solver.hpp"

namespace semap {

/// What a manifest (or a loaded descriptor) says about one plugin.
struct PluginManifest {
  std::filesystem::path library;  ///< the .so
  std::string name;
  Category category = Category::Solver;
  std::string version;
  std::string summary;
  unsigned abi = 0;
  std::string kernelVersion;  ///< the SDK version it was built against
  std::string compiler;       ///< its descriptor's compiler tag
  std::string cxxAbi;         ///< its descriptor's C++ ABI tag
  Capabilities capabilities;
  std::vector<ParamSpec> parameters;
};

/// The plugin folders searched, in order: $SEMAP_PLUGIN_PATH (':'-separated),
/// the build tree's plugin folder next to the running program, and the
/// install prefix's lib/semap/plugins.
std::vector<std::filesystem::path> pluginSearchPath();
/// What is wrong with the folders SEMAP_PLUGIN_PATH names, one line each
/// ("SEMAP_PLUGIN_PATH names /x/biuld/plugins, which does not exist"): a
/// typo there otherwise shows only as "no plugin named ...". Empty when
/// every entry is a folder.
std::vector<std::string> pluginPathProblems();
/// The tail of a "no plugin named ..." message, after its open parenthesis:
/// "searched A:B, set SEMAP_PLUGIN_PATH to add folders)" and then
/// "; <problem>" for each of pluginPathProblems().
std::string searchedFoldersText(const std::vector<std::filesystem::path>& searchPath);

/// A file in a plugin folder that does not make a usable plugin entry.
struct PluginProblem {
  std::filesystem::path file;  ///< the library or manifest at fault
  std::string message;         ///< the sentence, starting with the file's path
};

/// What the plugin folders hold, read from the manifests (nothing loaded).
struct PluginScan {
  std::vector<PluginManifest> plugins;   ///< the first of each category and name on the search path, sorted
  std::vector<PluginManifest> shadowed;  ///< later ones of the same category and name in other folders
  std::vector<PluginProblem> problems;   ///< manifests without their library, libraries without a manifest,
                                         ///< malformed manifests, two plugins of one name in one folder
};

/// Reads every manifest on `searchPath`; never throws for a bad file (it
/// becomes a problem).
PluginScan scanPluginFolders(const std::vector<std::filesystem::path>& searchPath = pluginSearchPath());

/// Lists plugins from their JSON manifests without loading them:
/// scanPluginFolders().plugins, with each problem logged as a warning (once
/// per process, however often the folders are scanned).
std::vector<PluginManifest> discoverPlugins(const std::vector<std::filesystem::path>& searchPath = pluginSearchPath());

/// Loads `library`, checks its descriptor field by field, and creates the
/// instance. Throws PluginError with a sentence that names the file and the
/// mismatch (ABI number, descriptor size/alignment, category, compiler, C++
/// ABI, kernel version, a factory that throws or returns null). The returned
/// pointer's deleter keeps the library loaded until the instance is gone.
std::shared_ptr<Plugin> loadPluginFile(const std::filesystem::path& library);

/// Reads the descriptor and creates the instance once to describe it fully
/// (capabilities, parameters); used by semap-manifest at build time.
PluginManifest describePluginFile(const std::filesystem::path& library);

/// "did you mean 'x'?" for a plugin name, or "": as didYouMean, and also a
/// candidate equal to `name` but for case (`SARSOP`) and the one candidate
/// `name` is a prefix of (`sampl`, at least 3 characters).
std::string didYouMeanPluginName(const std::string& name, const std::vector<std::string>& candidates);

/// Loads the library `manifest` lists and compares what it declares with the
/// manifest, as loadSolver() and the others do: throws PluginError naming the
/// file when the loader refuses it or when the manifest is stale (its name,
/// version, ABI, build tags, capabilities or parameters differ from the
/// library's; the message names the field). Returns a note, or "": a kernel
/// version that differs only in the patch number is allowed and noted. What
/// `semap plugins --check` runs for each plugin.
std::string verifyPlugin(const PluginManifest& manifest);

/// Finds the plugin `name` of `category` on the search path and loads it,
/// wrapped so every call that throws comes back as PluginError naming it.
/// Throws PluginError with "did you mean" when no such plugin exists, and
/// when its manifest is stale (the library declares another name, category,
/// version, capabilities or parameters).
std::shared_ptr<Solver> loadSolver(const std::string& name);
/// As loadSolver, for the inference category.
std::shared_ptr<InferenceBackend> loadInferenceBackend(const std::string& name);
/// As loadSolver, for the partitioner category.
std::shared_ptr<Partitioner> loadPartitioner(const std::string& name);

/// The manifest of plugin `name` of `category` on `searchPath`; throws
/// PluginError with "did you mean" (or "it is a <other category>") otherwise.
PluginManifest findPlugin(Category category, const std::string& name,
                          const std::vector<std::filesystem::path>& searchPath = pluginSearchPath());

/// Loads plugin `name` of `category` and returns it guarded (the instance is a
/// Solver, InferenceBackend or Partitioner according to `category`).
std::shared_ptr<Plugin> loadPlugin(Category category, const std::string& name);

/// Wraps an instance (loaded or built in-process, e.g. in a test) so that
/// every call is guarded: semap errors pass through with their type, any other
/// exception becomes PluginError naming the plugin, configure() fills in
/// defaults and refuses undeclared or invalid values (an instance never
/// configured gets its defaults before its first solve/prepare/partition), and results that break
/// the interface's contract (a partition missing a placement, a marginal
/// outside [0,1], a policy of the wrong size) are refused with PluginError.
std::shared_ptr<Solver> guard(std::shared_ptr<Solver> solver);
/// As above, for inference backends.
std::shared_ptr<InferenceBackend> guard(std::shared_ptr<InferenceBackend> backend);
/// As above, for partitioners.
std::shared_ptr<Partitioner> guard(std::shared_ptr<Partitioner> partitioner);

/// Checks a set of values against declared specs: fills defaults, converts
/// Int to Real where wanted, and throws InputError naming `plugin` for an
/// undeclared name (with "did you mean") or an invalid value.
ParamSet completeParams(const std::string& plugin, const std::vector<ParamSpec>& specs, const ParamSet& given);

/// Writes the manifest JSON beside a plugin (<lib>.json).
void writeManifest(const PluginManifest& manifest, const std::filesystem::path& jsonPath);
/// Reads a manifest; throws InputError naming the file if it is malformed.
PluginManifest readManifest(const std::filesystem::path& jsonPath);
/// The manifest as JSON text (what writeManifest writes), e.g. for `semap plugins --json`.
std::string manifestToJson(const PluginManifest& manifest, int indent = 2);

}  // namespace semap
