#pragma once
// The conformance harness: every plugin of a category found in the build
// tree's plugin folder (SEMAP_PLUGIN_DIR) runs its category's suite. A new
// plugin is checked as soon as it is built; a category without plugins
// skips with a message instead of failing.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "semap/plugin/loader.hpp"

namespace semap::conformance {

/// The manifests of `category` in the build tree's plugin folder.
inline std::vector<PluginManifest> pluginsOf(Category category) {
  std::vector<PluginManifest> out;
  for (auto& m : discoverPlugins({std::filesystem::path(SEMAP_PLUGIN_DIR)}))
    if (m.category == category) out.push_back(std::move(m));
  return out;
}

/// A gtest-safe test name for a plugin.
inline std::string testName(const ::testing::TestParamInfo<PluginManifest>& info) {
  std::string s;
  for (char c : info.param.name) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s.empty() ? "unnamed" : s;
}

/// Loads the plugin in `m`'s library (not by name: exactly this file), guarded.
template <typename Interface>
std::shared_ptr<Interface> load(const PluginManifest& m) {
  auto p = std::dynamic_pointer_cast<Interface>(loadPluginFile(m.library));
  if (!p) throw PluginError(m.name, "does not implement its category's interface");
  auto g = guard(p);
  g->configure(ParamSet());  // every default
  return g;
}

/// Every declared default passes its own spec, and configure() accepts them.
inline void checkDeclaredParameters(const PluginManifest& m, Plugin& plugin) {
  std::vector<ParamSpec> specs = plugin.parameters();
  ASSERT_EQ(specs.size(), m.parameters.size()) << "manifest of " << m.name << " is stale";
  for (const auto& s : specs) {
    ParamValue v = s.defaultValue;
    auto err = checkParam(s, v);
    EXPECT_FALSE(err) << m.name << ": " << err.value_or("");
    EXPECT_FALSE(s.help.empty()) << m.name << ": parameter '" << s.name << "' has no help text";
  }
  EXPECT_NO_THROW(plugin.configure(ParamSet(specs)));
}

}  // namespace semap::conformance
