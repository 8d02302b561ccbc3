// semap-manifest PLUGIN.so [--category C --name N]: writes PLUGIN.json beside
// the plugin, from the plugin's own descriptor and declared parameters. Run at
// build time by semap_add_plugin, which passes its CATEGORY and NAME: a
// plugin whose descriptor says otherwise is refused there, not listed under a
// name its file does not have.
#include <iostream>
#include <string>

#include "semap/core/error.hpp"
#include "semap/plugin/loader.hpp"

namespace {
constexpr const char* kUsage =
    "usage: semap-manifest PLUGIN.so [--category CATEGORY --name NAME]\n"
    "  writes PLUGIN.json beside PLUGIN.so from the plugin's descriptor and parameters;\n"
    "  with --category/--name, refuses a plugin whose descriptor (SEMAP_EXPORT_PLUGIN) says otherwise\n";
}

int main(int argc, char** argv) {
  std::string file, category, name;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if ((a == "--category" || a == "--name") && i + 1 < argc) {
      (a == "--category" ? category : name) = argv[++i];
    } else if (file.empty() && !a.empty() && a[0] != '-') {
      file = a;
    } else {
      std::cerr << "semap-manifest: unexpected argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (file.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  try {
    std::filesystem::path lib(file);
    semap::PluginManifest m = semap::describePluginFile(lib);
    const std::string declared = semap::toString(m.category);
    if ((!category.empty() && category != declared) || (!name.empty() && name != m.name)) {
      std::cerr << "semap-manifest: " << file << ": semap_add_plugin says " << (category.empty() ? declared : category)
                << " plugin '" << (name.empty() ? m.name : name) << "', the plugin's descriptor (SEMAP_EXPORT_PLUGIN) "
                << declared << " plugin '" << m.name << "'; make them agree (NAME is the plugin's name and its "
                << "file's, libsemap-NAME.so)\n";
      return 1;
    }
    std::filesystem::path json = lib;
    json.replace_extension(".json");
    semap::writeManifest(m, json);
  } catch (const std::exception& e) {
    std::cerr << "semap-manifest: " << e.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << "semap-manifest: " << file << ": an exception that is not a std::exception\n";
    return 1;
  }
  return 0;
}
