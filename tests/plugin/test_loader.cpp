// The loader: every broken fixture is refused with a sentence naming the
// file and the mismatch, without crashing; good plugins load, and the
// guarded instance turns foreign exceptions into PluginError.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "semap/core/error.hpp"
#include "semap/plugin/descriptor.hpp"
#include "semap/plugin/loader.hpp"
#include "fixture_folder.hpp"

using namespace semap;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

using test::fixture;
using test::PluginFolder;

/// The PluginError message of loading `file`, or "" if it loaded.
std::string refusal(const fs::path& file) {
  try {
    auto p = loadPluginFile(file);
    return p ? "" : "null instance";
  } catch (const PluginError& e) {
    return e.what();
  }
}

pomdp::Model twoStateModel() {
  pomdp::Model m;
  m.stateNames = {"a", "b"};
  m.actionNames = {"stay"};
  m.observationNames = {"o"};
  pomdp::SparseMatrix t(2, 2), o(2, 1);
  t.insert(0, 0) = 1;
  t.insert(1, 1) = 1;
  o.insert(0, 0) = 1;
  o.insert(1, 0) = 1;
  m.transition = {t};
  m.observation = {o};
  m.reward = Eigen::MatrixXd::Constant(2, 1, 1.0);
  m.discount = 0.5;
  m.initialBelief = pomdp::Vector::Constant(2, 0.5);
  return m;
}

}  // namespace

TEST(Loader, LoadsAGoodPluginAndKeepsItsLibraryAlive) {
  std::shared_ptr<Plugin> p = loadPluginFile(fixture("good"));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->info().name, "fixture");
  EXPECT_EQ(p->info().category, Category::Solver);
  auto solver = std::dynamic_pointer_cast<Solver>(p);
  ASSERT_TRUE(solver);
  p.reset();  // the aliasing solver pointer still owns the instance and the library
  pomdp::Model m = twoStateModel();
  SolveResult r = solver->solve(m, m.initialBelief, {}, 1);
  EXPECT_EQ(r.status, pomdp::SolveStatus::Converged);
  EXPECT_DOUBLE_EQ(r.lowerBound, 2.0);
}

TEST(Loader, RefusesAMissingFile) {
  std::string msg = refusal(fixture("does-not-exist"));
  EXPECT_THAT(msg, HasSubstr("fixture-does-not-exist.so"));
  EXPECT_THAT(msg, HasSubstr("no such plugin file"));
}

TEST(Loader, RefusesAFileThatIsNotALibrary) {
  std::string msg = refusal(fixture("not-a-library"));
  EXPECT_THAT(msg, HasSubstr("fixture-not-a-library.so"));
  EXPECT_THAT(msg, HasSubstr("is not a loadable shared library"));
}

TEST(Loader, RefusesAFolder) {
  std::string msg = refusal(fs::path(SEMAP_FIXTURE_DIR));
  EXPECT_THAT(msg, HasSubstr("is not a regular file"));
}

TEST(Loader, RefusesAnOlderAbi) {
  std::string msg = refusal(fixture("old-abi"));
  EXPECT_THAT(msg, HasSubstr("fixture-old-abi.so"));
  EXPECT_THAT(msg, HasSubstr("built for plugin ABI 0, this kernel has ABI 1"));
  EXPECT_THAT(msg, HasSubstr("rebuild the plugin"));
}

TEST(Loader, RefusesANewerAbi) {
  std::string msg = refusal(fixture("new-abi"));
  EXPECT_THAT(msg, HasSubstr("fixture-new-abi.so"));
  EXPECT_THAT(msg, HasSubstr("built for plugin ABI 2, this kernel has ABI 1"));
  EXPECT_THAT(msg, HasSubstr("needs a newer semap kernel"));
}

TEST(Loader, RefusesAWrongDescriptorSize) {
  std::string msg = refusal(fixture("wrong-size"));
  EXPECT_THAT(msg, HasSubstr("fixture-wrong-size.so"));
  EXPECT_THAT(msg, HasSubstr("its descriptor is " + std::to_string(sizeof(semap_plugin_descriptor) + 8) + " bytes"));
  EXPECT_THAT(msg, HasSubstr("expects " + std::to_string(sizeof(semap_plugin_descriptor)) + " bytes"));
}

TEST(Loader, RefusesALibraryWithoutDescriptor) {
  std::string msg = refusal(fixture("no-descriptor"));
  EXPECT_THAT(msg, HasSubstr("fixture-no-descriptor.so"));
  EXPECT_THAT(msg, HasSubstr("has no semap plugin descriptor"));
  EXPECT_THAT(msg, HasSubstr("SEMAP_EXPORT_PLUGIN"));
}

TEST(Loader, RefusesAnUnknownCategory) {
  std::string msg = refusal(fixture("unknown-category"));
  EXPECT_THAT(msg, HasSubstr("fixture-unknown-category.so"));
  EXPECT_THAT(msg, HasSubstr("unknown plugin category 'planner'"));
}

TEST(Loader, RefusesAClassOfAnotherCategory) {
  std::string msg = refusal(fixture("wrong-interface"));
  EXPECT_THAT(msg, HasSubstr("fixture-wrong-interface.so"));
  EXPECT_THAT(msg, HasSubstr("declares category 'partitioner' but its class does not implement that interface"));
}

TEST(Loader, RefusesAnotherCompiler) {
  std::string msg = refusal(fixture("other-compiler"));
  EXPECT_THAT(msg, HasSubstr("built with compiler 'msvc-19', this kernel with '" SEMAP_COMPILER_TAG "'"));
}

TEST(Loader, RefusesAnotherKernelVersion) {
  std::string msg = refusal(fixture("other-kernel"));
  EXPECT_THAT(msg, HasSubstr("built against semap 99.0.0, this kernel is semap " SEMAP_VERSION_STRING));
}

TEST(Loader, CatchesAFactoryThatThrows) {
  std::string msg = refusal(fixture("factory-throws"));
  EXPECT_THAT(msg, HasSubstr("fixture-factory-throws.so"));
  EXPECT_THAT(msg, HasSubstr("its factory threw std::runtime_error: cannot open the licence file"));
}

TEST(Loader, CatchesAFactoryThatReturnsNull) {
  std::string msg = refusal(fixture("factory-null"));
  EXPECT_THAT(msg, HasSubstr("its factory returned no instance"));
}

TEST(Loader, ManifestToolRefusesAnInvalidDefault) {
  try {
    describePluginFile(fixture("bad-default"));
    FAIL() << "a default outside its range was accepted";
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("the default of parameter 'ratio' = 2.0 is out of range [0, 1]"));
  }
}

TEST(Loader, ManifestRoundTripsEveryField) {
  PluginManifest m = describePluginFile(fixture("good"));
  fs::path json = fs::temp_directory_path() / ("semap-manifest-" + std::to_string(::getpid()) + ".json");
  writeManifest(m, json);
  PluginManifest back = readManifest(json);
  fs::remove(json);
  EXPECT_EQ(back.name, "fixture");
  EXPECT_EQ(back.category, Category::Solver);
  EXPECT_EQ(back.version, "1.0");
  EXPECT_EQ(back.abi, 1u);
  EXPECT_EQ(back.kernelVersion, SEMAP_VERSION_STRING);
  EXPECT_TRUE(back.capabilities.anytime);
  EXPECT_FALSE(back.capabilities.upperBound);
  ASSERT_EQ(back.parameters.size(), 4u);
  EXPECT_EQ(back.parameters[0].name, "fail");
  EXPECT_EQ(back.parameters[0].type, ParamType::Choice);
  EXPECT_EQ(back.parameters[0].choices.size(), 6u);
  EXPECT_EQ(back.parameters[1].type, ParamType::Int);
  EXPECT_EQ(std::get<int64_t>(back.parameters[1].defaultValue), 42);
  EXPECT_EQ(*back.parameters[1].max, 100.0);
  EXPECT_EQ(std::get<double>(back.parameters[2].defaultValue), 0.5);
  EXPECT_EQ(back.parameters[3].help, "a boolean parameter");
}

TEST(Loader, MalformedManifestNamesFileLineAndColumn) {
  fs::path json = fs::temp_directory_path() / ("semap-bad-manifest-" + std::to_string(::getpid()) + ".json");
  std::ofstream(json) << "{\n  \"name\": \"x\",\n  \"category\" \"solver\"\n}\n";
  try {
    readManifest(json);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(json.string() + ":3:21"));
  }
  fs::remove(json);
}

TEST(Loader, DiscoversFindsAndLoadsGuardedByName) {
  PluginFolder folder;
  std::vector<PluginManifest> found = discoverPlugins({folder.dir});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].name, "fixture");
  EXPECT_EQ(found[0].library, folder.dir / "libsemap-fixture.so");

  EXPECT_EQ(pluginSearchPath().front(), fs::weakly_canonical(folder.dir));
  auto solver = loadSolver("fixture");
  ASSERT_TRUE(solver);
  EXPECT_EQ(solver->info().name, "fixture");

  try {
    loadSolver("fixtur");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no solver plugin named 'fixtur'; did you mean 'fixture'?"));
  }
  try {
    loadPartitioner("fixture");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'fixture' is a solver plugin, not a partitioner plugin"));
  }
}

TEST(Guard, ForeignExceptionsBecomePluginErrorsNamingThePlugin) {
  auto solver = guard(std::dynamic_pointer_cast<Solver>(loadPluginFile(fixture("good"))));
  pomdp::Model m = twoStateModel();
  ParamSet params;
  params.set("fail", std::string("std"));
  solver->configure(params);
  try {
    solver->solve(m, m.initialBelief, {}, 1);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "fixture");
    EXPECT_THAT(e.what(), HasSubstr("plugin 'fixture': solve() threw std::out_of_range: index 7 out of range"));
  }
  params.set("fail", std::string("int"));
  solver->configure(params);
  EXPECT_THROW(solver->solve(m, m.initialBelief, {}, 1), PluginError);
  params.set("fail", std::string("model"));
  solver->configure(params);
  EXPECT_THROW(solver->solve(m, m.initialBelief, {}, 1), ModelError);  // semap errors keep their type
  params.set("fail", std::string("bad-policy"));
  solver->configure(params);
  try {
    solver->solve(m, m.initialBelief, {}, 1);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("alpha vector 0 of size 3 for 2 states"));
  }
  params.set("fail", std::string("configure"));
  EXPECT_THROW(solver->configure(params), PluginError);
}

TEST(Guard, ConfigureFillsDefaultsAndRefusesBadValues) {
  auto solver = guard(std::dynamic_pointer_cast<Solver>(loadPluginFile(fixture("good"))));
  ParamSet params;
  params.set("ratio", int64_t{1});  // an integer where a real is wanted is fine
  solver->configure(params);
  EXPECT_EQ(solver->params().getInt("answer"), 42);
  EXPECT_EQ(solver->params().getReal("ratio"), 1.0);
  ParamSet bad;
  bad.set("answr", int64_t{3});
  try {
    solver->configure(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin 'fixture' has no parameter 'answr'; did you mean 'answer'?"));
  }
  ParamSet range;
  range.set("answer", int64_t{101});
  try {
    solver->configure(range);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("parameter 'answer' = 101 is out of range [0, 100]"));
  }
}

TEST(Guard, PartitionerMustCoverEveryPlacementOnce) {
  auto part = guard(std::dynamic_pointer_cast<Partitioner>(loadPluginFile(fixture("bad-partitioner"))));
  world::WorldModel w;
  w.rooms = {{"kitchen", {}}};
  w.placements = {{"table", 0, {}, {}}, {"shelf", 0, {}, {}}};
  try {
    part->partition(w);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("left placement 'shelf' out of every partition"));
  }
}
