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
  Capabilities capabilities;
  std::vector<ParamSpec> parameters;
};

/// The plugin folders searched, in order: $SEMAP_PLUGIN_PATH (':'-separated),
/// the build tree's plugin folder next to the running program, and the
/// install prefix's lib/semap/plugins.
std::vector<std::filesystem::path> pluginSearchPath();

/// Lists plugins from their JSON manifests without loading them. Libraries
/// without a manifest are skipped with a warning.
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

/// Finds the plugin `name` of `category` on the search path and loads it,
/// wrapped so every call that throws comes back as PluginError naming it.
/// Throws PluginError with "did you mean" when no such plugin exists.
std::shared_ptr<Solver> loadSolver(const std::string& name);
std::shared_ptr<InferenceBackend> loadInferenceBackend(const std::string& name);
std::shared_ptr<Partitioner> loadPartitioner(const std::string& name);

/// Writes/reads the manifest JSON beside a plugin (<lib>.json).
void writeManifest(const PluginManifest& manifest, const std::filesystem::path& jsonPath);
PluginManifest readManifest(const std::filesystem::path& jsonPath);

}  // namespace semap
