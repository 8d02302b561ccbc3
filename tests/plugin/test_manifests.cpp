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

namespace {

/// The manifest of the folder's fixture, changed by `change` and written back.
template <typename F>
void rewrite(const PluginFolder& folder, F change) {
  const fs::path json = folder.dir / "libsemap-fixture.json";
  PluginManifest m = readManifest(json);
  change(m);
  writeManifest(m, json);
}

/// The PluginError message of loadSolver(name), or "".
std::string loadByName(const std::string& name) {
  try {
    loadSolver(name);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(StaleManifest, TheMessageNamesTheParameterFieldThatDiffers) {
  PluginFolder folder;
  rewrite(folder, [](PluginManifest& m) { m.parameters[2].min = -10.0; });  // ratio: [0, 1] in the library
  const std::string msg = loadByName("fixture");
  EXPECT_THAT(msg, HasSubstr("is stale (parameter 'ratio': min -10 in the manifest, 0 in the library); rebuild"));
  EXPECT_THAT(msg, Not(HasSubstr("{"))) << "not two JSON dumps";
  try {
    verifyPlugin(readManifest(folder.dir / "libsemap-fixture.json"));
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("parameter 'ratio': min -10 in the manifest, 0 in the library"));
  }
  rewrite(folder, [](PluginManifest& m) {
    m.parameters[2].min = 0.0;
    m.parameters[3].help = "edited";
  });
  EXPECT_THAT(loadByName("fixture"),
              HasSubstr("parameter 'verbose': help 'edited' in the manifest, 'a boolean parameter' in the library"));
}

TEST(StaleManifest, TheMessageNamesTheCapabilityThatDiffers) {
  PluginFolder folder;
  rewrite(folder, [](PluginManifest& m) { m.capabilities.upperBound = true; });
  EXPECT_THAT(loadByName("fixture"),
              HasSubstr("is stale (capability upper_bound true in the manifest, false in the library)"));
}

TEST(StaleManifest, AKernelPatchDifferenceIsAllowedByCheckAndLoaderAlike) {
  // abi-policy.md: the patch number may differ; --check said "refused" while every command loaded it
  PluginFolder folder;
  const std::string ours = describePluginFile(folder.dir / "libsemap-fixture.so").kernelVersion;
  const std::string patched = ours.substr(0, ours.rfind('.')) + ".99";
  ASSERT_NE(patched, ours);
  rewrite(folder, [&](PluginManifest& m) { m.kernelVersion = patched; });
  std::string note;
  EXPECT_NO_THROW(note = verifyPlugin(readManifest(folder.dir / "libsemap-fixture.json")));
  EXPECT_THAT(note, HasSubstr("the manifest says kernel version " + patched + ", the library " + ours +
                              ": only the patch number differs, which the loader allows"));
  EXPECT_EQ(loadByName("fixture"), "");
  // another minor version is stale for both
  rewrite(folder, [](PluginManifest& m) { m.kernelVersion = "7.3.0"; });
  EXPECT_THROW(verifyPlugin(readManifest(folder.dir / "libsemap-fixture.json")), PluginError);
  EXPECT_THAT(loadByName("fixture"), HasSubstr("is stale (kernel version 7.3.0 in the manifest, " + ours));
}

TEST(StaleManifest, AnInconsistentLibraryIsNamedAsSuchNotAsAStaleManifest) {
  // the good manifest beside a library whose default is outside its own
  // range: semap-manifest would refuse it too, so advising it misleads
  PluginFolder folder;
  const std::string msg = loadRefusal(folder, "bad-default");
  EXPECT_THAT(msg, HasSubstr("plugin 'fixture': the default of parameter 'ratio' = 2.0 is out of range [0, 1]"));
  EXPECT_THAT(msg, Not(HasSubstr("stale")));
  EXPECT_THAT(msg, Not(HasSubstr("semap-manifest")));
}

TEST(LoaderMessages, ALibraryThatDoesNotLoadEndsWithDlerrorNotAnErrnoText) {
  std::string msg;
  try {
    loadPluginFile(fixture("not-a-library"));
  } catch (const PluginError& e) {
    msg = e.what();
  }
  EXPECT_THAT(msg, HasSubstr("fixture-not-a-library.so: is not a loadable shared library ("));
  EXPECT_THAT(msg, Not(HasSubstr("Bad file descriptor")));
  EXPECT_THAT(msg, Not(HasSubstr("boost::dll")));
  ASSERT_FALSE(msg.empty());
  EXPECT_EQ(msg.back(), ')') << msg;
}
