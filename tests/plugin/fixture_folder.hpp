#pragma once
// A temporary plugin folder holding a copy of the good fixture solver and its
// manifest, put first on SEMAP_PLUGIN_PATH while it lives.
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "semap/plugin/loader.hpp"

namespace semap::test {

inline std::filesystem::path fixture(const std::string& kind) {
  return std::filesystem::path(SEMAP_FIXTURE_DIR) / ("fixture-" + kind + ".so");
}

struct PluginFolder {
  std::filesystem::path dir;
  std::string previous;
  bool hadPrevious = false;
  PluginFolder() {
    static std::atomic<int> counter{0};
    namespace fs = std::filesystem;
    dir = fs::temp_directory_path() /
          ("semap-plugin-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::create_directories(dir);
    fs::copy_file(fixture("good"), dir / "libsemap-fixture.so", fs::copy_options::overwrite_existing);
    writeManifest(describePluginFile(dir / "libsemap-fixture.so"), dir / "libsemap-fixture.json");
    if (const char* p = std::getenv("SEMAP_PLUGIN_PATH")) {
      previous = p;
      hadPrevious = true;
    }
    ::setenv("SEMAP_PLUGIN_PATH", dir.c_str(), 1);
  }
  ~PluginFolder() {
    if (hadPrevious) ::setenv("SEMAP_PLUGIN_PATH", previous.c_str(), 1);
    else ::unsetenv("SEMAP_PLUGIN_PATH");
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

}  // namespace semap::test
