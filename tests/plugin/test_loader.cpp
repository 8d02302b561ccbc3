// The loader: every broken fixture is refused with a sentence naming the
// file and the mismatch, without crashing; good plugins load, and the
// guarded instance turns foreign exceptions into PluginError.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "fixture_folder.hpp"
#include "semap/core/error.hpp"
#include "semap/plugin/descriptor.hpp"
#include "semap/plugin/loader.hpp"
#include "two_state_model.hpp"

using namespace semap;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

using test::fixture;

/// A partitioner returning exactly the partitions it was given.
class GivenPartitions : public Partitioner {
 public:
  explicit GivenPartitions(std::vector<world::Partition> parts) : parts_(std::move(parts)) {}
  PluginInfo info() const override { return {"given", Category::Partitioner, "1.0", "returns what it was given"}; }
  std::vector<world::Partition> partition(const world::WorldModel&) override { return parts_; }

 private:
  std::vector<world::Partition> parts_;
};

/// The text of `file`.
std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// `text` with the first `from` replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// Replaces the first `from` in `file` by `to` (read first, then written).
void edit(const fs::path& file, const std::string& from, const std::string& to) {
  const std::string text = replaced(slurp(file), from, to);
  std::ofstream(file) << text;
}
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

/// twoStateModel with one IR factor of two choices: commit to a (+1 in a,
/// -1 in b) or to b; flattened, 1 x 3 joint actions (null, a, b).
pomdp::Model twoStateModelWithInformationReward() {
  pomdp::Model m = test::twoStateModel();
  m.name = "two-ir";
  pomdp::InformationRewardFactor f;
  f.name = "commit_state";
  f.choiceNames = {"a", "b"};
  f.rewards = {pomdp::Vector::Zero(2), pomdp::Vector::Zero(2)};
  f.rewards[0] << 1, -1;
  f.rewards[1] << -1, 1;
  m.informationRewards.push_back(f);
  m.initialBelief << 0.8, 0.2;
  return m;
}

/// A solver declaring informationRewards (or not) that records the model it gets.
class RecordingSolver : public Solver {
 public:
  explicit RecordingSolver(bool informationRewards) : informationRewards_(informationRewards) {}
  PluginInfo info() const override { return {"recording", Category::Solver, "1.0", "records its model"}; }
  Capabilities capabilities() const override {
    Capabilities c;
    c.informationRewards = informationRewards_;
    return c;
  }
  SolveResult solve(const pomdp::Model& model, const pomdp::Vector& belief, const pomdp::Termination&, uint64_t,
                    const ProgressCallback&) override {
    seen = model;
    SolveResult r;
    r.status = pomdp::SolveStatus::Converged;
    r.policy.vectors.push_back({pomdp::Vector::Zero(model.numStates()), 0, {}});
    r.lowerBound = 0;
    (void)belief;
    return r;
  }
  pomdp::Model seen;

 private:
  bool informationRewards_;
};

}  // namespace

TEST(Loader, LoadsAGoodPluginAndKeepsItsLibraryAlive) {
  std::shared_ptr<Plugin> p = loadPluginFile(fixture("good"));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->info().name, "fixture");
  EXPECT_EQ(p->info().category, Category::Solver);
  auto solver = std::dynamic_pointer_cast<Solver>(p);
  ASSERT_TRUE(solver);
  p.reset();  // the aliasing solver pointer still owns the instance and the library
  pomdp::Model m = test::twoStateModel();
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
  EXPECT_THAT(msg, HasSubstr("built for plugin ABI 1, this kernel has ABI 2"));
  EXPECT_THAT(msg, HasSubstr("rebuild the plugin"));
}

TEST(Loader, RefusesANewerAbi) {
  std::string msg = refusal(fixture("new-abi"));
  EXPECT_THAT(msg, HasSubstr("fixture-new-abi.so"));
  EXPECT_THAT(msg, HasSubstr("built for plugin ABI 3, this kernel has ABI 2"));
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
  EXPECT_EQ(back.abi, static_cast<unsigned>(SEMAP_PLUGIN_ABI_VERSION));
  EXPECT_EQ(back.kernelVersion, SEMAP_VERSION_STRING);
  EXPECT_TRUE(back.capabilities.anytime);
  EXPECT_FALSE(back.capabilities.upperBound);
  ASSERT_EQ(back.parameters.size(), 5u);
  EXPECT_EQ(back.parameters[0].name, "fail");
  EXPECT_EQ(back.parameters[0].type, ParamType::Choice);
  EXPECT_EQ(back.parameters[0].choices.size(), 11u);
  EXPECT_EQ(back.parameters[4].name, "policy");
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
  pomdp::Model m = test::twoStateModel();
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
  params.set("fail", std::string("model"));  // about the model: keeps its type (exit code 1), names the plugin
  solver->configure(params);
  try {
    solver->solve(m, m.initialBelief, {}, 1);
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin 'fixture': observation has probability zero"));
  }
  params.set("fail", std::string("misuse"));  // a kernel helper misused inside the plugin: its bug (exit code 3)
  solver->configure(params);
  try {
    solver->solve(m, m.initialBelief, {}, 1);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "fixture");
    EXPECT_THAT(e.what(), HasSubstr("plugin 'fixture': solve() threw semap::Error: policy: alpha vector 0 has 2 "
                                    "entries, the belief 3"));
  } catch (const Error& e) {
    FAIL() << "not a PluginError: " << e.what();
  }
  params.set("fail", std::string("interrupted"));  // a limit's Interrupted let out: its bug, said as such
  solver->configure(params);
  try {
    solver->solve(m, m.initialBelief, {}, 1);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin 'fixture': solve() let semap::Interrupted escape (stopped in set-up): "
                                    "catch it where the limit stops the work"));
    EXPECT_THAT(e.what(), HasSubstr("semap::stoppedDuringSetUp"));
  }
  params.set("fail", std::string("refuse"));  // configure() refusing a combination: bad input, with the plugin's name
  try {
    solver->configure(params);
    FAIL();
  } catch (const PluginError& e) {
    FAIL() << "a refusal in configure() taken for the plugin's bug: " << e.what();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin 'fixture': fail = refuse is refused with answer = 42"));
  }
  params.set("fail", std::string("error"));  // a kernel type misused inside the plugin: its bug, not bad input
  solver->configure(params);
  try {
    solver->solve(m, m.initialBelief, {}, 1);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "fixture");
    EXPECT_THAT(e.what(), HasSubstr("plugin 'fixture': solve() threw semap::Error: "));
    EXPECT_THAT(e.what(), HasSubstr("parameter 'no_such_parameter' is not declared (declared: "));
  }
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

TEST(Guard, RunningOutOfMemoryIsAModelTooLargeNotAPluginBug) {
  auto solver = guard(std::dynamic_pointer_cast<Solver>(loadPluginFile(fixture("good"))));
  pomdp::Model m = test::twoStateModel();
  ParamSet params;
  params.set("fail", std::string("memory"));
  solver->configure(params);
  try {
    solver->solve(m, m.initialBelief, {}, 1);
    FAIL();
  } catch (const PluginError& e) {
    FAIL() << "a PluginError (exit 3, the plugin's fault): " << e.what();
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin 'fixture': solve() ran out of memory (std::bad_alloc)"));
    EXPECT_THAT(e.what(), HasSubstr("--memory MB"));
  }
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

TEST(Guard, PartitionNamesMustBeUniqueNonEmptyAndWithoutSlash) {
  world::WorldModel w;
  w.rooms = {{"kitchen", {}}};
  w.placements = {{"table", 0, {}, {}}, {"shelf", 0, {}, {}}};
  auto refusalOf = [&](std::vector<world::Partition> parts) -> std::string {
    try {
      guard(std::make_shared<GivenPartitions>(std::move(parts)))->partition(w);
      return "";
    } catch (const PluginError& e) {
      return e.what();
    }
  };
  EXPECT_EQ(refusalOf({{"a", {0}, {}}, {"b", {1}, {}}}), "");
  EXPECT_THAT(refusalOf({{"a", {0}, {}}, {"a", {1}, {}}}),
              HasSubstr("plugin 'given': partition() returned two partitions named 'a'"));
  EXPECT_THAT(refusalOf({{"", {0, 1}, {}}}), HasSubstr("named '' (a partition's name must be non-empty"));
  EXPECT_THAT(refusalOf({{"../a", {0, 1}, {}}}), HasSubstr("named '../a'"));
}

TEST(Loader, AnInfoThatThrowsANonStandardExceptionIsRefusedNotFatal) {
  try {
    describePluginFile(fixture("info-throws"));  // what semap-manifest runs
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("fixture-info-throws.so: plugin 'fixture': info(), capabilities() or parameters() threw an "
                          "exception that is not a std::exception"));
  }
  // the good fixture's manifest beside a library whose info() throws (in a
  // folder of its own: a path once loaded may stay loaded)
  PluginFolder folder;
  const fs::path dir = folder.dir / "throwing";
  fs::create_directories(dir);
  fs::copy_file(fixture("info-throws"), dir / "libsemap-fixture.so");
  fs::copy_file(folder.dir / "libsemap-fixture.json", dir / "libsemap-fixture.json");
  ::setenv("SEMAP_PLUGIN_PATH", dir.c_str(), 1);  // the folder restores it
  try {
    loadSolver("fixture");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin 'fixture': info(), capabilities() or parameters() threw an exception"));
  }
}

TEST(Loader, AStaleManifestIsRefusedWhenLoadingByName) {
  PluginFolder folder;
  const fs::path json = folder.dir / "libsemap-fixture.json";
  edit(json, "\"answer\"", "\"answr\"");
  // the run configuration checks values against the manifest: the library must still agree
  try {
    loadSolver("fixture");
    FAIL() << "a manifest listing another parameter was accepted";
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr(json.string() + ": the manifest of solver plugin 'fixture' is stale (parameters"));
    EXPECT_THAT(e.what(), HasSubstr("answr"));
  }
  EXPECT_THROW(verifyPlugin(readManifest(json)), PluginError);
  edit(json, "\"answr\"", "\"answer\"");
  EXPECT_NO_THROW(verifyPlugin(readManifest(json)));
  EXPECT_NO_THROW(loadSolver("fixture"));
  edit(json, "\"version\": \"1.0\"", "\"version\": \"0.9\"");
  try {
    verifyPlugin(readManifest(json));
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is stale (version 0.9 in the manifest, 1.0 in the library)"));
  }
}

TEST(Loader, ScanReportsOrphansStrayLibrariesAndDuplicates) {
  PluginFolder first, second;
  // a manifest whose library is gone, a library without a manifest
  fs::copy_file(first.dir / "libsemap-fixture.json", first.dir / "libsemap-gone.json");
  fs::copy_file(fixture("old-abi"), first.dir / "libsemap-old.so");
  // the same plugin in a second folder: shadowed; twice in one folder: ambiguous
  fs::copy_file(second.dir / "libsemap-fixture.so", second.dir / "libsemap-twin.so");
  std::ofstream(second.dir / "libsemap-twin.json")
      << replaced(slurp(second.dir / "libsemap-fixture.json"), "libsemap-fixture.so", "libsemap-twin.so");
  PluginScan scan = scanPluginFolders({first.dir, second.dir});
  ASSERT_EQ(scan.plugins.size(), 1u);
  EXPECT_EQ(scan.plugins[0].library, first.dir / "libsemap-fixture.so");
  ASSERT_EQ(scan.shadowed.size(), 1u);
  EXPECT_EQ(scan.shadowed[0].library, second.dir / "libsemap-fixture.so");
  std::string all;
  for (const auto& p : scan.problems) all += p.message + "\n";
  EXPECT_EQ(scan.problems.size(), 3u) << all;
  EXPECT_THAT(all, HasSubstr((first.dir / "libsemap-gone.json").string() +
                             ": a plugin manifest without its library libsemap-gone.so"));
  EXPECT_THAT(all, HasSubstr((first.dir / "libsemap-old.so").string() + ": no manifest libsemap-old.json beside it"));
  EXPECT_THAT(all,
              HasSubstr((second.dir / "libsemap-twin.so").string() + ": a second solver plugin named 'fixture' in"));
  // a name whose library was skipped says so
  try {
    findPlugin(Category::Solver, "old", {first.dir});
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no manifest libsemap-old.json beside it"));
  }
}

TEST(Guard, ASolverWithoutInformationRewardsSolvesTheFlattenedModel) {
  // the fixture declares no informationRewards: it must get the joint-action
  // model, and its policy come back as the flattened model's, split into
  // domain action + IR choices
  semap::test::PluginFolder folder;
  auto solver = loadSolver("fixture");
  ASSERT_FALSE(solver->capabilities().informationRewards);
  ParamSet params;
  params.set("policy", std::string("rewards"));  // one vector R(., a) per action it is given
  solver->configure(params);
  const pomdp::Model ir = twoStateModelWithInformationReward();
  const pomdp::Model flat = pomdp::flattenInformationRewards(ir);
  ASSERT_EQ(flat.numActions(), 3);
  const SolveResult r = solver->solve(ir, ir.initialBelief, {}, 1);
  const SolveResult rf = solver->solve(flat, flat.initialBelief, {}, 1);
  ASSERT_EQ(r.policy.size(), 3u) << "the solver was not given the flattened model";
  ASSERT_EQ(rf.policy.size(), 3u);
  for (size_t j = 0; j < r.policy.size(); ++j) {
    EXPECT_TRUE(r.policy.vectors[j].values.isApprox(rf.policy.vectors[j].values)) << j;
    const pomdp::FlattenedAction split = pomdp::splitFlattenedAction(ir, rf.policy.vectors[j].action);
    EXPECT_EQ(r.policy.vectors[j].action, split.action) << j;
    EXPECT_EQ(r.policy.vectors[j].irChoices, split.irChoices) << j;
  }
  EXPECT_EQ(r.policy.vectors[0].irChoices, std::vector<int>{-1});  // null
  EXPECT_EQ(r.policy.vectors[1].irChoices, std::vector<int>{0});   // commit to a
  EXPECT_EQ(r.policy.vectors[2].irChoices, std::vector<int>{1});   // commit to b
  EXPECT_DOUBLE_EQ(r.lowerBound, rf.lowerBound);
  EXPECT_DOUBLE_EQ(r.lowerBound, 1.0 + 0.8 - 0.2);  // stay (1) + commit to a at b0 = (0.8, 0.2)
  EXPECT_EQ(r.policy.vectors[r.policy.best(ir.initialBelief)].irChoices, std::vector<int>{0});
  for (const auto& alpha : r.policy.vectors) EXPECT_EQ(alpha.action, 0);
}

TEST(Guard, ASolverWithInformationRewardsGetsTheFactoredModel) {
  const pomdp::Model ir = twoStateModelWithInformationReward();
  auto declares = std::make_shared<RecordingSolver>(true);
  guard(std::shared_ptr<Solver>(declares))->solve(ir, ir.initialBelief, {}, 1);
  EXPECT_EQ(declares->seen.numActions(), 1);
  EXPECT_EQ(declares->seen.informationRewards.size(), 1u);
  auto ignores = std::make_shared<RecordingSolver>(false);
  const SolveResult r = guard(std::shared_ptr<Solver>(ignores))->solve(ir, ir.initialBelief, {}, 1);
  EXPECT_EQ(ignores->seen.numActions(), 3);
  EXPECT_TRUE(ignores->seen.informationRewards.empty());
  EXPECT_EQ(r.policy.vectors[0].irChoices, std::vector<int>{-1});
  // a model without IR factors reaches either as it is
  const pomdp::Model plain = test::twoStateModel();
  guard(std::shared_ptr<Solver>(ignores))->solve(plain, plain.initialBelief, {}, 1);
  EXPECT_EQ(ignores->seen.numActions(), 1);
}

TEST(Guard, ASolverWithoutInformationRewardsIsRefusedWhenFlatteningIsTooLarge) {
  pomdp::Model ir = twoStateModelWithInformationReward();
  const auto factor = ir.informationRewards[0];
  for (int i = 1; i < 13; ++i) ir.informationRewards.push_back(factor);  // 3^13 > 10^6 joint actions
  auto ignores = std::make_shared<RecordingSolver>(false);
  try {
    guard(std::shared_ptr<Solver>(ignores))->solve(ir, ir.initialBelief, {}, 1);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "recording");
    EXPECT_THAT(e.what(), HasSubstr("plugin 'recording': does not declare the informationRewards capability"));
    EXPECT_THAT(e.what(), HasSubstr("1594323 actions, too many"));
  }
  EXPECT_EQ(ignores->seen.numActions(), 0) << "the solver was called";
  auto declares = std::make_shared<RecordingSolver>(true);
  guard(std::shared_ptr<Solver>(declares))->solve(ir, ir.initialBelief, {}, 1);
  EXPECT_EQ(declares->seen.informationRewards.size(), 13u);
}
