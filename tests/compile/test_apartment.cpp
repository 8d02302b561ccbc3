// The paper's apartment through the whole front: DSL -> partitions ->
// program -> one POMDP-IR per room, solved by every solver plugin; and
// golden files of what `semap compile` writes.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "semap/compile/compiler.hpp"
#include "semap/dsl/loader.hpp"
#include "semap/plugin/loader.hpp"
#include "semap/pomdp/io.hpp"

using namespace semap;

namespace {

const std::string kApartment = std::string(SEMAP_SOURCE_DIR) + "/examples/apartment/static.world";

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Compares `actual` with the golden file; SEMAP_UPDATE_GOLDEN=1 rewrites it.
void expectGolden(std::string actual, const std::string& name) {
  // source locations name files by absolute path: make them checkout-independent
  const std::string root = std::string(SEMAP_SOURCE_DIR) + "/";
  for (size_t at = actual.find(root); at != std::string::npos; at = actual.find(root, at))
    actual.replace(at, root.size(), "<src>/");
  const std::string path = std::string(SEMAP_SOURCE_DIR) + "/tests/compile/golden/" + name;
  if (std::getenv("SEMAP_UPDATE_GOLDEN")) {
    std::ofstream(path, std::ios::binary) << actual;
    GTEST_SKIP() << "rewrote " << path;
  }
  std::string expected = readFile(path);
  ASSERT_FALSE(expected.empty()) << "missing golden file " << path << " (run with SEMAP_UPDATE_GOLDEN=1)";
  EXPECT_EQ(actual, expected) << "output differs from " << path
                              << "; if the change is intended, rerun with SEMAP_UPDATE_GOLDEN=1 and review the diff";
}

struct Apartment : ::testing::Test {
  world::WorldModel world = dsl::loadWorldOrThrow(kApartment);
  std::vector<world::Partition> parts = compile::makePartitions(world);
  int partitionNamed(const std::string& name) const {
    for (size_t i = 0; i < parts.size(); ++i)
      if (parts[i].name == name) return static_cast<int>(i);
    return -1;
  }
};

}  // namespace

TEST_F(Apartment, RoomsGiveThePaperStateSpaces) {
  // Per room with `none`: kitchen 3, living room 4, dining room 2, bedroom 3
  // values per object (ALGORITHMS.md); three objects; robot over the room's placements.
  ASSERT_EQ(parts.size(), 4u);
  const std::map<std::string, int> states{{"kitchen", 2 * 27}, {"living_room", 3 * 64}, {"dining_room", 1 * 8}, {"bedroom", 2 * 27}};
  compile::Compiler compiler(world, loadInferenceBackend("exact"));
  for (const auto& p : parts) {
    ASSERT_TRUE(states.count(p.name)) << p.name;
    auto cp = compiler.compilePartition(p);
    EXPECT_EQ(cp.model.numStates(), states.at(p.name)) << p.name;
    EXPECT_EQ(cp.model.informationRewards.size(), 3u);
    EXPECT_NO_THROW(cp.model.validate());
    EXPECT_EQ(compile::partitionSize(world, p).states, static_cast<size_t>(cp.model.numStates()));
  }
  // the whole house as one flat model is far larger than all rooms together
  world::Partition whole{"whole", {}, {}};
  for (size_t q = 0; q < world.placements.size(); ++q) whole.placements.push_back(static_cast<int>(q));
  EXPECT_EQ(compile::partitionSize(world, whole).states, 8u * 9 * 9 * 9);
}

TEST_F(Apartment, LivingRoomIsSolvedByEverySolverPlugin) {
  compile::Compiler compiler(world, loadInferenceBackend("exact"));
  int living = partitionNamed("living_room");
  ASSERT_GE(living, 0);
  auto cp = compiler.compilePartition(parts[living]);
  auto manifests = discoverPlugins();
  int solvers = 0;
  for (const auto& m : manifests) {
    if (m.category != Category::Solver) continue;
    ++solvers;
    auto solver = loadSolver(m.name);
    solver->configure(ParamSet(solver->parameters()));
    pomdp::Termination t;
    t.timeLimitSeconds = 3;
    SolveResult r = solver->solve(cp.model, cp.model.initialBelief, t, 7);
    ASSERT_NE(r.status, pomdp::SolveStatus::Failed) << m.name << ": " << r.message;
    ASSERT_FALSE(r.policy.empty()) << m.name;
    // Committing is worth nothing at the uniform belief, so the value is at
    // least that of doing nothing (0) and at most an IR reward per object per step.
    EXPECT_GE(r.lowerBound, -1e-6) << m.name;
    EXPECT_LE(r.lowerBound, 3 * world.objective.commitReward / (1 - world.discount) + 1e-6) << m.name;
    if (r.upperBound) {
      EXPECT_GE(*r.upperBound + 1e-6, r.lowerBound) << m.name;
    }
    // the policy's first action is a domain action of the model
    int a = r.policy.action(cp.model.initialBelief);
    EXPECT_GE(a, 0);
    EXPECT_LT(a, cp.model.numActions());
  }
  EXPECT_GE(solvers, 3) << "expected perseus, pbvi and sarsop in the build";
}

TEST_F(Apartment, GoldenProgram) {
  compile::Compiler compiler(world, loadInferenceBackend("exact"));
  expectGolden(compiler.problogProgram(compile::GlobalBelief::initial(world)), "static.pl");
}

TEST_F(Apartment, GoldenDiningRoomPomdp) {
  compile::Compiler compiler(world, loadInferenceBackend("exact"));
  int dining = partitionNamed("dining_room");
  ASSERT_GE(dining, 0);
  auto cp = compiler.compilePartition(parts[dining]);
  expectGolden(pomdp::toPomdpString(pomdp::flattenInformationRewards(cp.model)), "static-dining_room.pomdp");
}
