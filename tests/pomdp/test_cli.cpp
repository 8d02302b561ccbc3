// `semap solve` and `semap evaluate` end to end through the built program.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "semap/pomdp/evaluate.hpp"
#include "semap/pomdp/io.hpp"
#include "semap/pomdp/policy_io.hpp"
#include "tiger_fixtures.hpp"

namespace fs = std::filesystem;
using namespace semap::pomdp;

namespace {

struct CliResult {
  int code;
  std::string out, err;
};

/// Runs semap with `args`; `shell` (e.g. "ulimit -v 400000; ") goes before it.
CliResult runCli(const std::string& args, const std::string& shell = "") {
  const fs::path dir = fs::temp_directory_path() / ("semap_pomdp_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string cmd =
      shell + std::string(SEMAP_CLI) + " " + args + " >" + (dir / "out").string() + " 2>" + (dir / "err").string();
  const int status = std::system(cmd.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "out"), slurp(dir / "err")};
}

std::string tigerFile() { return std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/tiger.95.POMDP"; }

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("semap_pomdp_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

}  // namespace

TEST(PomdpCli, EvaluateMatchesTheLibraryWithTheSameSeed) {
  const Policy p = fixtures::thresholdPolicy();
  const fs::path policy = scratch("threshold.policy");
  writePolicyFile(p, policy.string(), "tiger.95");
  CliResult r = runCli("--seed 11 --threads 1 evaluate " + tigerFile() + " " + policy.string() + " --runs 200 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EvaluateOptions o;
  o.runs = 200;
  o.seed = 11;
  EvaluateResult e = evaluatePolicy(readPomdpFile(tigerFile()), p, o);
  EXPECT_EQ(j["mean"].get<double>(), e.mean);
  EXPECT_EQ(j["ci95"].get<double>(), e.ci95);
  EXPECT_EQ(j["runs"].get<int>(), 200);
  EXPECT_EQ(j["scoring"], "discounted");
  EXPECT_EQ(j["lookahead"], false);
  EXPECT_EQ(j["policy_value"].get<double>(), p.value(readPomdpFile(tigerFile()).initialBelief));
  CliResult ahead =
      runCli("--seed 11 evaluate " + tigerFile() + " " + policy.string() + " --runs 200 --lookahead --json");
  ASSERT_EQ(ahead.code, 0) << ahead.err;
  o.lookahead = true;
  EXPECT_EQ(nlohmann::json::parse(ahead.out)["mean"].get<double>(),
            evaluatePolicy(readPomdpFile(tigerFile()), p, o).mean);
  CliResult text = runCli("--seed 11 evaluate " + tigerFile() + " " + policy.string() + " --runs 200");
  EXPECT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("tiger.95: mean"), std::string::npos) << text.out;
}

// a file that is there but wrong is bad input (1); one that is not there, a
// folder, or a path the system refuses is bad usage (2), for every command
TEST(PomdpCli, BadFilesExitWithOneAndTheLocation) {
  const std::string bad = std::string(SEMAP_SOURCE_DIR) + "/tests/pomdp/bad/unknown_state.pomdp";
  CliResult r = runCli("solve " + bad + " --solver sarsop");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("unknown_state.pomdp:6:9: error: unknown state 'c'"), std::string::npos) << r.err;
  CliResult e = runCli("evaluate " + tigerFile() + " /nonexistent.policy");
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("policy: File does not exist: /nonexistent.policy"), std::string::npos) << e.err;
  for (const std::string& command :
       std::vector<std::string>{"solve /", "graph " + tigerFile() + " /", "evaluate / " + tigerFile()}) {
    CliResult folder = runCli(command);
    EXPECT_EQ(folder.code, 2) << command;
    EXPECT_NE(folder.err.find("File is actually a directory: /"), std::string::npos) << folder.err;
  }
  const fs::path loop = scratch("loop");
  fs::remove(loop);
  fs::create_symlink(loop, loop);
  CliResult looped = runCli("solve '" + loop.string() + "'");
  EXPECT_EQ(looped.code, 2);
  EXPECT_NE(looped.err.find("Too many levels of symbolic links"), std::string::npos) << looped.err;
  CliResult s = runCli("evaluate " + tigerFile() + " " + tigerFile() + " --scoring sometimes");
  EXPECT_EQ(s.code, 2);
  CliResult h = runCli("evaluate " + tigerFile() + " " + tigerFile() + " --horizon 2000000000");
  EXPECT_EQ(h.code, 2) << "a flag's value out of range is a usage error, as one CLI11 cannot convert";
  EXPECT_NE(h.err.find("--horizon: must be at most"), std::string::npos) << h.err;
}

TEST(PomdpCli, SolveTigerWritesAPolicyAndJson) {
  if (!fs::exists(std::string(SEMAP_PLUGIN_DIR) + "/libsemap-perseus.so")) GTEST_SKIP() << "perseus plugin not built";
  const fs::path policy = scratch("tiger.policy");
  CliResult r = runCli("--seed 1 solve " + tigerFile() + " --solver perseus --timeout 10 --json -o " + policy.string());
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["problem"], "tiger.95");
  EXPECT_EQ(j["solver"], "perseus");
  EXPECT_NEAR(j["lower_bound"].get<double>(), 19.37, 19.37 * 0.005);
  EXPECT_GT(j["alpha_vectors"].get<int>(), 0);
  EXPECT_TRUE(j.contains("upper_bound") && j.contains("status") && j.contains("seconds"));
  Policy p = readPolicyFile(policy.string());
  EXPECT_EQ(p.size(), j["alpha_vectors"].get<size_t>());
  CliResult e = runCli("--seed 2 evaluate " + tigerFile() + " " + policy.string() + " --runs 2000 --json");
  ASSERT_EQ(e.code, 0) << e.err;
  auto ej = nlohmann::json::parse(e.out);
  EXPECT_NEAR(ej["mean"].get<double>(), j["lower_bound"].get<double>(), 3 * ej["ci95"].get<double>());
}

TEST(PomdpCli, SolveAndEvaluateReadPomdpxToo) {
  if (!fs::exists(std::string(SEMAP_PLUGIN_DIR) + "/libsemap-sarsop.so")) GTEST_SKIP() << "sarsop plugin not built";
  const std::string tiger = std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/pomdpx/Tiger.pomdpx";
  const fs::path policy = scratch("tiger-x.policy");
  CliResult r = runCli("solve " + tiger + " --solver sarsop --timeout 10 --json -o " + policy.string());
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["problem"], "Tiger");
  EXPECT_NEAR(j["lower_bound"].get<double>(), 19.37, 19.37 * 0.005);
  CliResult e = runCli("evaluate " + tiger + " " + policy.string() + " --runs 500 --json");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(nlohmann::json::parse(e.out)["runs"], 500);

  const fs::path broken = scratch("broken.pomdpx");
  std::ofstream(broken) << "<?xml version=\"1.0\"?>\n<pomdpx>\n  <Discount>0.95</Discount>\n  <Variable>\n";
  CliResult b = runCli("solve " + broken.string());
  EXPECT_EQ(b.code, 1);
  EXPECT_NE(b.err.find(broken.string() + ":"), std::string::npos) << b.err;
}

TEST(PomdpCli, SolveNeverWritesThePolicyOverItsInput) {
  const fs::path copy = scratch("same.pomdp");
  fs::copy_file(tigerFile(), copy, fs::copy_options::overwrite_existing);
  const std::string before = [&] {
    std::ifstream in(copy);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  for (const std::string& output : {copy.string(), (copy.parent_path() / "." / copy.filename()).string()}) {
    const auto r = runCli("solve '" + copy.string() + "' --timeout 1 -o '" + output + "'");
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("that is the input file"), std::string::npos) << r.err;
  }
  std::ifstream in(copy);
  std::stringstream after;
  after << in.rdbuf();
  EXPECT_EQ(after.str(), before) << "the model file was overwritten";
  // an empty file name is refused by the command line itself (usage, exit 2)
  const auto empty = runCli("solve '" + copy.string() + "' --timeout 1 -o ''");
  EXPECT_EQ(empty.code, 2) << empty.err;
  EXPECT_NE(empty.err.find("--output: empty value"), std::string::npos) << empty.err;
}

TEST(PomdpCli, AModelTooLargeForTheMemoryIsAnErrorNamingTheFileNotACrash) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ulimit -v and AddressSanitizer's shadow memory do not mix";
#else
  // 120 bytes that declare five million states: the reader's tables need more
  // than the 400 MB the shell allows (the error was "internal error: std::bad_alloc", exit 4)
  const fs::path big = scratch("five-million.pomdp");
  {
    std::ofstream out(big);
    out << "discount: 0.95\nvalues: reward\nstates: 5000000\nactions: 2\nobservations: 2\n"
           "T: * identity\nO: * uniform\nR: * : * : * : * 1\n";
  }
  const auto r = runCli("solve '" + big.string() + "' --timeout 5", "ulimit -v 400000; ");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find(big.string() + ": error: out of memory while reading the model"), std::string::npos) << r.err;
#endif
}

TEST(PomdpCli, AnEmptyOptionValueIsAUsageError) {
  // CLI11 alone would leave `--timeout ""` unset (no limit) and take `--solver ""` for the default
  for (const std::string option : {"--timeout", "--solver", "--precision", "--memory"}) {
    const auto r = runCli("solve '" + tigerFile() + "' " + option + " ''");
    EXPECT_EQ(r.code, 2) << option << ": " << r.err;
    EXPECT_NE(r.err.find(option + ": empty value"), std::string::npos) << r.err;
  }
  const auto global = runCli("--seed 3 --set '' solve '" + tigerFile() + "'");
  EXPECT_EQ(global.code, 2) << global.err;
  EXPECT_NE(global.err.find("--set: empty value"), std::string::npos) << global.err;
  const auto positional = runCli("evaluate '" + tigerFile() + "' ''");
  EXPECT_EQ(positional.code, 2) << positional.err;
  EXPECT_NE(positional.err.find("policy: empty value"), std::string::npos) << positional.err;
}

TEST(PomdpCli, SolveRefusesANegativeIterationLimitAndOverflowingRewards) {
  const auto r = runCli("solve '" + tigerFile() + "' --max-iterations -1");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--max-iterations"), std::string::npos) << r.err;
  // rewards of 1e307: values overflow to inf (SARSOP crashed in its trial)
  std::ifstream in(tigerFile());
  std::stringstream text;
  text << in.rdbuf();
  std::string model = text.str();
  const std::string listen = "R:listen : * : * : * -1";
  ASSERT_NE(model.find(listen), std::string::npos);
  model.replace(model.find(listen), listen.size(), "R:listen : * : * : * 1e307");
  const fs::path big = scratch("big.pomdp");
  std::ofstream(big) << model;
  for (const char* solver : {"sarsop", "pbvi", "perseus"}) {
    const auto s = runCli("solve '" + big.string() + "' --solver " + solver + " --timeout 1");
    EXPECT_EQ(s.code, 1) << solver << ": " << s.err;
    EXPECT_NE(s.err.find("rescale the rewards"), std::string::npos) << solver << ": " << s.err;
  }
}

TEST(PomdpCli, EvaluateWarnsAboutAPolicyWrittenForAnotherModel) {
  const std::string paint = std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/paint.95.POMDP";
  const std::string standTiger = std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/stand-tiger.95.POMDP";
  const fs::path policy = scratch("paint.policy");
  ASSERT_EQ(runCli("solve '" + paint + "' --timeout 1 -o '" + policy.string() + "'").code, 0);
  const auto same = runCli("evaluate '" + paint + "' '" + policy.string() + "' --runs 10");
  EXPECT_EQ(same.code, 0);
  EXPECT_EQ(same.err.find("was written for model"), std::string::npos) << same.err;
  const auto other = runCli("evaluate '" + standTiger + "' '" + policy.string() + "' --runs 10");
  EXPECT_EQ(other.code, 0) << "both have 4 states: a warning, not an error";
  EXPECT_NE(other.err.find("the policy was written for model 'paint.95'"), std::string::npos) << other.err;
}

// SIGTERM (timeout, kill, a batch scheduler) stops a solve as Ctrl-C does,
// with its best policy written; --progress puts the progress lines into a
// log that is no terminal; -o is checked before the solve (audit I).
TEST(PomdpCli, SigtermStopsASolveWithItsPolicyAndProgressGoesToALog) {
  if (!fs::exists(std::string(SEMAP_PLUGIN_DIR) + "/libsemap-sarsop.so")) GTEST_SKIP() << "sarsop plugin not built";
  const std::string grid = std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/tiger-grid.POMDP";
  const fs::path dir = scratch("sigterm");
  fs::create_directories(dir);
  const std::string d = dir.string();
  {
    std::ofstream f(d + "/term.sh");
    f << SEMAP_CLI << " --threads 1 solve '" << grid << "' --solver sarsop --timeout 300 --progress --json -o '" << d
      << "/grid.policy' >'" << d << "/out' 2>'" << d << "/err' &\npid=$!\n"
      << "for i in $(seq 1 600); do grep -q ' lb ' '" << d << "/err' 2>/dev/null && break; sleep 0.1; done\n"
      << "kill -TERM $pid\nwait $pid\necho $? >'" << d << "/rc'\n";
  }
  ASSERT_EQ(std::system(("sh '" + d + "/term.sh'").c_str()), 0);
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  EXPECT_EQ(slurp(d + "/rc"), "0\n") << slurp(d + "/err");
  EXPECT_NE(slurp(d + "/err").find(" lb "), std::string::npos) << "progress lines without a terminal";
  const auto j = nlohmann::json::parse(slurp(d + "/out"));
  EXPECT_EQ(j.at("status"), "cancelled");
  EXPECT_LT(j.at("seconds").get<double>(), 300);
  EXPECT_GT(readPolicyFile(d + "/grid.policy").size(), 0u);
  // a folder that is not there is said before minutes of solving, not after
  const auto missing = runCli("solve '" + grid + "' --timeout 300 -o " + d + "/no/such/folder/grid.policy");
  EXPECT_EQ(missing.code, 1) << missing.err;
  EXPECT_NE(missing.err.find("does not exist"), std::string::npos) << missing.err;
  const auto folder = runCli("solve '" + grid + "' --timeout 300 -o " + d);
  EXPECT_NE(folder.err.find("that is a folder"), std::string::npos) << folder.err;
  // a policy the disk cannot take (here ulimit -f: 32 KB) is an error, after the
  // bounds are printed (RockSample_4_4: 257 states, so even its 9 blind-policy
  // vectors pass 32 KB)
  const std::string rock = std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/RockSample_4_4.pomdp";
  const auto full =
      runCli("--threads 1 solve '" + rock + "' --timeout 1 --json -o " + d + "/full.policy", "ulimit -f 64; ");
  EXPECT_EQ(full.code, 1) << full.err;
  EXPECT_NE(full.err.find("full.policy: write error"), std::string::npos) << full.err;
  const auto j2 = nlohmann::json::parse(full.out);
  EXPECT_TRUE(j2.at("policy").is_null());
  EXPECT_TRUE(std::isfinite(j2.at("lower_bound").get<double>()));
  EXPECT_FALSE(fs::exists(d + "/full.policy"));
}

TEST(PomdpCli, SolveStopsAtTheMemoryLimitWithItsBestPolicy) {
  if (!fs::exists(std::string(SEMAP_PLUGIN_DIR) + "/libsemap-sarsop.so")) GTEST_SKIP() << "sarsop plugin not built";
  // SARSOP's belief tree on tiger-grid grows by megabytes a second and does
  // not converge: 60 MB (the program itself takes about 20) stops it long
  // before the time limit, with a policy
  const std::string grid = std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/tiger-grid.POMDP";
  const fs::path policy = scratch("grid.policy");
  CliResult r = runCli("solve '" + grid + "' --solver sarsop --timeout 300 --memory 60 --json -o " + policy.string());
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "memory_limit");
  EXPECT_LT(j["seconds"].get<double>(), 300);
  // the bound found before the limit (under a sanitizer the program alone may
  // pass 60 MB, and the solve stops at its blind-policy start)
  EXPECT_TRUE(std::isfinite(j["lower_bound"].get<double>()));
  EXPECT_GT(readPolicyFile(policy.string()).size(), 0u);
  // the same key in the run configuration; a limit must be positive
  CliResult c = runCli("--set solver.memory=60 solve '" + grid + "' --solver sarsop --timeout 300 --json");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(nlohmann::json::parse(c.out)["status"], "memory_limit");
  for (const char* bad : {"--memory 0", "--memory -5"}) {
    const auto b = runCli("solve '" + tigerFile() + "' " + bad);
    EXPECT_EQ(b.code, 2) << bad << ": a flag's value out of range is a usage error: " << b.err;
    EXPECT_NE(b.err.find("--memory: must be positive"), std::string::npos) << b.err;
  }
  const auto z = runCli("--set solver.memory=0 solve '" + tigerFile() + "'");
  EXPECT_EQ(z.code, 1) << z.err;
  EXPECT_NE(z.err.find("is not a memory limit"), std::string::npos) << z.err;
  // without a limit tiger converges as before
  CliResult t = runCli("solve '" + tigerFile() + "' --solver sarsop --memory inf --json");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_EQ(nlohmann::json::parse(t.out)["status"], "converged");
}

TEST(PomdpCli, GraphDrawsTheSolvedTigerPolicy) {
  if (!fs::exists(std::string(SEMAP_PLUGIN_DIR) + "/libsemap-sarsop.so")) GTEST_SKIP() << "sarsop plugin not built";
  const fs::path policy = scratch("graph-tiger.policy");
  ASSERT_EQ(runCli("solve '" + tigerFile() + "' --solver sarsop -o " + policy.string()).code, 0);
  CliResult g = runCli("graph '" + tigerFile() + "' " + policy.string() + " --depth 4");
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_EQ(g.out.rfind("digraph \"tiger.95\" {", 0), 0u) << g.out;
  EXPECT_NE(g.out.find("n0 [label=\"listen"), std::string::npos) << g.out;
  EXPECT_NE(g.out.find("open-left"), std::string::npos) << g.out;
  EXPECT_NE(g.err.find("tiger.95: 5 beliefs, 10 edges"), std::string::npos) << g.err;
  const fs::path dot = scratch("tiger.dot");
  CliResult w = runCli("graph '" + tigerFile() + "' " + policy.string() + " -o " + dot.string());
  ASSERT_EQ(w.code, 0) << w.err;
  std::ifstream in(dot);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), g.out);
  for (const char* bad : {"--depth -1", "--min-prob 2", "--branch -3", "--max-nodes 0"}) {
    CliResult b = runCli("graph '" + tigerFile() + "' " + policy.string() + " " + bad);
    EXPECT_EQ(b.code, 2) << bad << ": " << b.err;
  }
  CliResult other =
      runCli("graph '" + std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp/paint.95.POMDP' " + policy.string());
  EXPECT_EQ(other.code, 1) << other.err;
  EXPECT_NE(other.err.find("entries but"), std::string::npos) << other.err;
  EXPECT_EQ(runCli("graph '" + tigerFile() + "' " + policy.string() + " -o " + policy.string()).code, 1)
      << "the output may not be an input";
}

// PBVI on a room of 8 placements (the rooms example's study). The paper's
// exploratory expansion keeps adding moves (a move's successor lies at L1 = 2
// from every belief at the old position), so B never holds a belief certain
// enough to commit, and the greedy runs that could find one follow the free
// doNothing, the best vector at b0: 0, against a policy that finds the book.
// Pineau et al. 2006's random-action expansion (SSRA) finds some value; the
// greedy runs that step past a wait that commits to nothing (past_waits, the
// default) find about what Perseus does (1.28 in 10 s).
TEST(PomdpCli, PbviFindsValueOnARoomWhereTheWaitingPolicyFindsNone) {
  const fs::path rooms = scratch("rooms");
  CliResult compiled = runCli("compile " + std::string(SEMAP_SOURCE_DIR) +
                              "/examples/rooms/rooms.world --emit pomdpx --out " + rooms.string());
  ASSERT_EQ(compiled.code, 0) << compiled.err;
  auto lowerBound = [&](const std::string& settings) {
    CliResult r = runCli("--threads 1 " + settings + " solve " + (rooms / "rooms-study.pomdpx").string() +
                         " --solver pbvi --timeout 60 --json");
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(r.out).at("lower_bound").get<double>();
  };
  // both converge on their belief sets of 3000 in about a second
  EXPECT_NEAR(lowerBound("--set solver.past_waits=false"), 0.0, 1e-9);
  EXPECT_GT(lowerBound("--set solver.past_waits=false --set solver.expansion=random"), 0.2);
  // this one goes on to the time limit; 100 sweeps take about 3 s
  EXPECT_GT(lowerBound("--set solver.max_iterations=100"), 1.0);
}
