// What semap-manifest (describePluginFile), `semap plugins --check`
// (verifyPlugin) and the loader (loadSolver) say about a plugin's
// declarations and its manifest: parameter names no run could set, stale
// manifests naming the field that differs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "semap/core/error.hpp"
#include "semap/plugin/loader.hpp"
#include "fixture_folder.hpp"

using namespace semap;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;
using test::fixture;
using test::PluginFolder;

namespace {

/// The PluginError message of describing `file` (what semap-manifest runs), or "".
std::string describeRefusal(const fs::path& file) {
  try {
    describePluginFile(file);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "";
}

/// The PluginError message of loadSolver("fixture") with `library` beside the
/// good fixture's manifest, in a folder of its own (a path once loaded may
/// stay loaded), or "".
std::string loadRefusal(PluginFolder& folder, const std::string& library) {
  const fs::path dir = folder.dir / library;
  fs::create_directories(dir);
  fs::copy_file(fixture(library), dir / "libsemap-fixture.so");
  fs::copy_file(folder.dir / "libsemap-fixture.json", dir / "libsemap-fixture.json");
  ::setenv("SEMAP_PLUGIN_PATH", dir.c_str(), 1);  // the folder restores it
  try {
    loadSolver("fixture");
  } catch (const PluginError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ParameterNames, AGeneralSolveKeyIsRefusedByTheManifestToolAndTheLoader) {
  // [solver] max_iterations sets the termination: the plugin's own would keep its default forever
  const std::string msg = describeRefusal(fixture("reserved-param"));
  EXPECT_THAT(msg, HasSubstr("fixture-reserved-param.so: plugin 'fixture' declares parameter 'max_iterations', a "
                             "general solve key of [solver] (timeout, precision, max_iterations, memory)"));
  EXPECT_THAT(msg, HasSubstr("read the termination instead, or rename the parameter"));
  PluginFolder folder;
  EXPECT_THAT(loadRefusal(folder, "reserved-param"),
              HasSubstr("declares parameter 'max_iterations', a general solve key"));
}

TEST(ParameterNames, NameIsRefusedInEveryCategory) {
  EXPECT_THAT(describeRefusal(fixture("name-param")),
              HasSubstr("declares parameter 'name', but 'name' is the [solver] key that chooses the plugin"));
  PluginFolder folder;
  EXPECT_THAT(loadRefusal(folder, "name-param"), HasSubstr("declares parameter 'name', but 'name' is the"));
}

TEST(ParameterNames, ANameThatIsNotATomlBareKeyIsRefused) {
  // the printed configuration writes names unquoted: 'a.b = 1.5' reads back as a table
  EXPECT_THAT(describeRefusal(fixture("unquotable-param")),
              HasSubstr("declares parameter 'a.b', which is not a TOML bare key (only letters, digits, '_' and '-')"));
  PluginFolder folder;
  EXPECT_THAT(loadRefusal(folder, "unquotable-param"), HasSubstr("'a.b', which is not a TOML bare key"));
  EXPECT_EQ(describeRefusal(fixture("good")), "") << "fail, answer, ratio, verbose, policy are fine";
}
