// The `semap` program's foundation commands, end to end: plugins listing,
// --version, config checking, exit codes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fixture_folder.hpp"
#include "semap/core/version.hpp"
#include "semap/pomdp/model_file.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace {

struct CliRun {
  int rc = -1;
  std::string out;  // stdout and stderr together
};

/// Runs the shell command `cmd` (stderr joined to stdout).
CliRun shell(const std::string& cmd);

CliRun semapCli(const std::string& args, const std::string& pluginPath) {
  return shell("SEMAP_PLUGIN_PATH='" + pluginPath + "' '" SEMAP_CLI "' " + args + " 2>&1");
}

/// Writes dir/two.pomdp: two states, one action, reward 1; returns its path.
std::filesystem::path writeTwoStatePomdp(const std::filesystem::path& dir) {
  const std::filesystem::path model = dir / "two.pomdp";
  std::ofstream(model) << "discount: 0.9\nvalues: reward\nstates: 2\nactions: 1\nobservations: 1\n"
                          "T: 0\nidentity\nO: 0\nuniform\nR: 0 : * : * : * 1\n";
  return model;
}

CliRun shell(const std::string& cmd) {
  CliRun r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  int status = ::pclose(pipe);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace

TEST(Cli, Version) {
  CliRun r = semapCli("--version", "");
  EXPECT_EQ(r.rc, 0);
  EXPECT_THAT(r.out, HasSubstr("semap " SEMAP_VERSION_STRING));
}

TEST(Cli, PluginsListsParametersAndChecksLoading) {
  semap::test::PluginFolder folder;
  CliRun r = semapCli("plugins --category solver --check", folder.dir.string());
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("solver fixture 1.0  a solver fixture for the loader tests"));
  EXPECT_THAT(r.out, HasSubstr("load check:   ok (loaded)"));
  EXPECT_THAT(r.out, HasSubstr("capabilities: anytime, deterministic"));
  EXPECT_THAT(r.out, HasSubstr("answer   int     default 42"));
  EXPECT_THAT(r.out, HasSubstr("[0, 100]"));
  EXPECT_THAT(r.out, HasSubstr("an integer parameter"));

  CliRun json = semapCli("plugins --json --category solver", folder.dir.string());
  EXPECT_EQ(json.rc, 0);
  EXPECT_THAT(json.out, HasSubstr("\"name\": \"fixture\""));
  EXPECT_THAT(json.out, HasSubstr("\"default\": 42"));

  CliRun none = semapCli("plugins --category partitioner", folder.dir.string());
  EXPECT_EQ(none.rc, 0);
  EXPECT_THAT(none.out, Not(HasSubstr("fixture")));
}

TEST(Cli, PluginsCheckReportsARefusedPluginWithExitCode3) {
  semap::test::PluginFolder folder;
  // a library whose manifest looks fine but that the loader refuses
  std::filesystem::copy_file(semap::test::fixture("other-kernel"), folder.dir / "libsemap-stale.so");
  std::ifstream in(folder.dir / "libsemap-fixture.json");
  std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  json.replace(json.find("libsemap-fixture.so"), std::string("libsemap-fixture.so").size(), "libsemap-stale.so");
  json.replace(json.find("\"name\": \"fixture\""), std::string("\"name\": \"fixture\"").size(), "\"name\": \"stale\"");
  std::ofstream(folder.dir / "libsemap-stale.json") << json;
  CliRun r = semapCli("plugins --check", folder.dir.string());
  EXPECT_EQ(r.rc, 3) << r.out;
  EXPECT_THAT(r.out, HasSubstr("refused: "));
  EXPECT_THAT(r.out, HasSubstr("built against semap 99.0.0"));
}

TEST(Cli, BadCategoryAndUsageExitCodes) {
  CliRun r = semapCli("plugins --category solvr", "");
  EXPECT_EQ(r.rc, 2) << "a value not among the flag's choices is a usage error";
  EXPECT_THAT(r.out, HasSubstr("did you mean 'solver'?"));
  EXPECT_EQ(semapCli("--no-such-option plugins", "").rc, 2);
  EXPECT_EQ(semapCli("", "").rc, 2);
  CliRun other = semapCli("--set solver.name=exact config", SEMAP_PLUGIN_DIR);
  EXPECT_EQ(other.rc, 1);
  EXPECT_THAT(other.out, HasSubstr("no solver plugin named 'exact' ('exact' is an inference plugin)"));
  CliRun level = semapCli("--log-level loud plugins", "");
  EXPECT_EQ(level.rc, 2);
  EXPECT_THAT(level.out, HasSubstr("unknown log level 'loud'"));
  CliRun seed = semapCli("--seed -1 plugins", "");
  EXPECT_EQ(seed.rc, 2);
  EXPECT_THAT(seed.out, HasSubstr("the seed must be a whole number >= 0"));
  EXPECT_EQ(semapCli("--threads 100000 plugins", "").rc, 2);
  CliRun big = semapCli("--seed 99999999999999999999999 plugins", "");
  EXPECT_EQ(big.rc, 2) << "CLI11 saturated it to 2^64 - 1";
  EXPECT_THAT(big.out, HasSubstr("at most 18446744073709551615"));
  CliRun typo = semapCli("--seed 3 solv x.pomdp", "");
  EXPECT_EQ(typo.rc, 2);
  EXPECT_THAT(typo.out, HasSubstr("unknown command 'solv'; did you mean 'solve'?"));
  EXPECT_THAT(semapCli("frobnicate", "").out, HasSubstr("unknown command 'frobnicate'"));
}

TEST(Cli, ConfigChecksAndPrints) {
  semap::test::PluginFolder folder;
  std::filesystem::path toml = folder.dir / "run.toml";
  std::ofstream(toml) << "[solver]\nname = \"fixture\"\nanswer = 5\n[run]\nsteps = 3\n";
  CliRun ok = semapCli("--config '" + toml.string() + "' --set solver.timeout=2 config", folder.dir.string());
  EXPECT_EQ(ok.rc, 0) << ok.out;
  EXPECT_THAT(ok.out, HasSubstr("name = \"fixture\""));
  EXPECT_THAT(ok.out, HasSubstr("answer = 5"));
  EXPECT_THAT(ok.out, HasSubstr("timeout = 2.0"));
  EXPECT_THAT(ok.out, HasSubstr("steps = 3"));

  std::ofstream(toml) << "[solver]\nname = \"fixture\"\nanswr = 5\n";
  CliRun bad = semapCli("--config '" + toml.string() + "' config", folder.dir.string());
  EXPECT_EQ(bad.rc, 1);
  EXPECT_THAT(bad.out, HasSubstr(toml.string() + ":3:1: error: unknown key 'answr'"));
  EXPECT_THAT(bad.out, HasSubstr("did you mean 'answer'?"));
}

TEST(Cli, GlobalOptionsMayFollowTheCommand) {
  // docs/experiments.md lists --config, --set, --seed and --threads among the
  // options of `semap run`; they were refused after the command
  semap::test::PluginFolder folder;
  std::filesystem::path toml = folder.dir / "run.toml";
  std::ofstream(toml) << "[solver]\nname = \"fixture\"\nanswer = 5\n";
  CliRun after = semapCli("config --config '" + toml.string() + "' --set solver.timeout=2 --threads 1 --seed 3",
                          folder.dir.string());
  EXPECT_EQ(after.rc, 0) << after.out;
  EXPECT_THAT(after.out, HasSubstr("answer = 5"));
  EXPECT_THAT(after.out, HasSubstr("timeout = 2.0"));
  CliRun bad = semapCli("config --set solver.answr=5 --config '" + toml.string() + "'", folder.dir.string());
  EXPECT_EQ(bad.rc, 1) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("unknown key 'answr'"));
  EXPECT_EQ(semapCli("config --no-such-option", folder.dir.string()).rc, 2);
}

TEST(Cli, ProbAndCompileTakeTheInferenceParametersOfTheRunConfig) {
  semap::test::PluginFolder folder;
  const std::filesystem::path program = folder.dir / "chain.pl";
  {
    std::ofstream out(program);
    out << "0.5::a(0).\n";
    for (int i = 1; i <= 30; ++i) out << "0.5::a(" << i << ") :- a(" << i - 1 << ").\n0.5::a(" << i << ").\n";
    out << "query(a(30)).\n";
  }
  CliRun ok = semapCli("prob '" + program.string() + "'", SEMAP_PLUGIN_DIR);
  EXPECT_EQ(ok.rc, 0) << ok.out;
  EXPECT_THAT(ok.out, HasSubstr("a(30):\t"));
  // a node budget too small for the program's OBDD: the backend must have been given it
  CliRun small = semapCli(
      "--set inference.max_nodes=1000 --set inference.order=index --set inference.compiler=obdd "
      "prob '" +
          program.string() + "'",
      SEMAP_PLUGIN_DIR);
  EXPECT_EQ(small.rc, 1) << small.out;
  EXPECT_THAT(small.out, HasSubstr("max_nodes = 1000"));
  CliRun bogus = semapCli("--set inference.order=bogus compile '" + std::string(SEMAP_SOURCE_DIR) +
                              "/examples/apartment/static.world' --emit problog --out '" + folder.dir.string() + "'",
                          SEMAP_PLUGIN_DIR);
  EXPECT_EQ(bogus.rc, 1) << bogus.out;
  EXPECT_THAT(bogus.out, HasSubstr("parameter 'order' must be one of"));
}

// `prob --stats` says what the backend did (the optional InferenceStatistics
// interface, through the kernel's guard): which compiler the exact backend
// kept; a backend without the interface prints no such line.
TEST(Cli, ProbStatsSaysWhichCompilerTheExactBackendKept) {
  semap::test::PluginFolder folder;
  const std::filesystem::path program = folder.dir / "alarm.pl";
  {
    std::ofstream(program) << "0.1::burglary. 0.2::earthquake.\nalarm :- burglary. alarm :- earthquake.\n"
                              "evidence(alarm).\nquery(burglary).\n";
  }
  const std::string file = " prob '" + program.string() + "' --stats";
  CliRun plain = semapCli(file, SEMAP_PLUGIN_DIR);
  ASSERT_EQ(plain.rc, 0) << plain.out;
  EXPECT_THAT(plain.out, HasSubstr("exact: compiler obdd, variables 2, compile_seconds "));
  EXPECT_THAT(plain.out, HasSubstr(", bdd_nodes "));
  CliRun ddnnf = semapCli("--set inference.compiler=ddnnf" + file, SEMAP_PLUGIN_DIR);
  ASSERT_EQ(ddnnf.rc, 0) << ddnnf.out;
  EXPECT_THAT(ddnnf.out, HasSubstr("exact: compiler ddnnf, variables "));
  EXPECT_THAT(ddnnf.out, HasSubstr(", decisions "));
  EXPECT_THAT(ddnnf.out, HasSubstr("burglary:\t0.3571428571"));  // 0.1 / (1 - 0.9 * 0.8)
  CliRun sampling = semapCli(file + " --backend sampling", SEMAP_PLUGIN_DIR);
  ASSERT_EQ(sampling.rc, 0) << sampling.out;
  EXPECT_THAT(sampling.out, Not(HasSubstr("sampling: compiler")));
  EXPECT_THAT(sampling.out, HasSubstr("sampling: effective sample size"));
}

// ProbLog2's `query:\tprobability` lines whatever the backend (a sampling
// run's `\t+- SE` broke scripts, audit K), and everything in --json.
TEST(Cli, ProbPrintsProbLogLinesOrOneJsonObject) {
  semap::test::PluginFolder folder;
  const std::filesystem::path program = folder.dir / "coin.pl";
  { std::ofstream(program) << "0.3::a. 0.6::b. c :- a. c :- b.\nquery(c). query(a).\n"; }
  const std::string file = "'" + program.string() + "'";
  for (const std::string backend : {"exact", "sampling"}) {
    CliRun text = shell("SEMAP_PLUGIN_PATH='" SEMAP_PLUGIN_DIR "' '" SEMAP_CLI "' prob " + file + " --backend " +
                        backend + " 2>/dev/null");
    ASSERT_EQ(text.rc, 0) << text.out;
    std::istringstream lines(text.out);
    int count = 0;
    for (std::string line; std::getline(lines, line); ++count) {
      const auto tab = line.find(":\t");
      ASSERT_NE(tab, std::string::npos) << line;
      size_t used = 0;
      const double p = std::stod(line.substr(tab + 2), &used);
      EXPECT_EQ(used, line.size() - tab - 2) << "the value is the rest of the line: " << line;
      EXPECT_GE(p, 0.0);
    }
    EXPECT_EQ(count, 2) << text.out;
    CliRun json = shell("SEMAP_PLUGIN_PATH='" SEMAP_PLUGIN_DIR "' '" SEMAP_CLI "' prob " + file + " --backend " +
                        backend + " --json 2>/dev/null");
    ASSERT_EQ(json.rc, 0) << json.out;
    const auto j = nlohmann::json::parse(json.out);
    EXPECT_EQ(j.at("backend"), backend);
    ASSERT_EQ(j.at("queries").size(), 2u);
    EXPECT_EQ(j.at("queries")[0].at("query"), "c");
    const double c = j.at("queries")[0].at("probability").get<double>();
    if (backend == "exact") {
      EXPECT_NEAR(c, 1 - 0.7 * 0.4, 1e-12);
      EXPECT_TRUE(j.at("queries")[0].at("standard_error").is_null());
    } else {
      const double se = j.at("queries")[0].at("standard_error").get<double>();
      EXPECT_GT(se, 0.0);
      EXPECT_NEAR(c, 1 - 0.7 * 0.4, 5 * se);
      EXPECT_GT(j.at("effective_sample_size").get<double>(), 0.0);
      EXPECT_EQ(j.at("evidence_probability").get<double>(), 1.0) << "no evidence";
      EXPECT_EQ(j.at("log_evidence_probability").get<double>(), 0.0);
    }
  }
}

// `problog mpe` and `problog sample`: the most probable world where the
// evidence holds, and worlds drawn from the program with the evidence by
// rejection.
TEST(Cli, ProbMpeAndSampleFollowProbLog) {
  semap::test::PluginFolder folder;
  const std::filesystem::path program = folder.dir / "alarm.pl";
  {
    std::ofstream(program) << "0.3::burglary. 0.2::earthquake. 0.7::hears(mary). 0.4::hears(john).\n"
                              "alarm :- burglary. alarm :- earthquake. calls(X) :- alarm, hears(X).\n"
                              "evidence(calls(john)). query(burglary). query(earthquake).\n";
  }
  const std::string run = "SEMAP_PLUGIN_PATH='" SEMAP_PLUGIN_DIR "' '" SEMAP_CLI "' prob '" + program.string() + "' ";
  CliRun mpe = shell(run + "--mpe 2>&1");
  EXPECT_EQ(mpe.rc, 0) << mpe.out;
  // burglary, no earthquake, john hears: 0.3 * 0.8 * 0.4 (mary is not in the relevant program)
  EXPECT_EQ(mpe.out, "burglary\n\\+earthquake\n% Probability: 0.096\n");
  CliRun json = shell(run + "--mpe --json 2>/dev/null");
  ASSERT_EQ(json.rc, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_NEAR(j.at("probability").get<double>(), 0.096, 1e-12);
  EXPECT_EQ(j.at("atoms").size(), 2u);
  EXPECT_EQ(j.at("facts").size(), 3u);
  CliRun sampling = shell(run + "--mpe --backend sampling 2>&1");
  EXPECT_EQ(sampling.rc, 1) << sampling.out;
  EXPECT_THAT(sampling.out, HasSubstr("'sampling' does not compute most probable explanations"));
  EXPECT_EQ(shell(run + "--mpe --sample 3 2>&1").rc, 2);

  // P(burglary | calls(john)) = 0.3 / (1 - 0.7 * 0.8) = 0.6818...
  const int n = 4000;
  CliRun samples = shell(run + "--sample " + std::to_string(n) + " --seed 7 2>/dev/null");
  ASSERT_EQ(samples.rc, 0) << samples.out.substr(0, 500);
  std::istringstream lines(samples.out);
  int worlds = 0, burglary = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line == "----")
      ++worlds;
    else if (line == "burglary.")
      ++burglary;
    else
      EXPECT_EQ(line, "earthquake.");
  }
  EXPECT_EQ(worlds, n);
  const double p = 0.3 / (1 - 0.7 * 0.8);
  EXPECT_NEAR(static_cast<double>(burglary) / n, p, 4 * std::sqrt(p * (1 - p) / n));
  EXPECT_EQ(shell(run + "--sample " + std::to_string(n) + " --seed 7 2>/dev/null").out, samples.out);
  EXPECT_NE(shell(run + "--sample " + std::to_string(n) + " --seed 8 2>/dev/null").out, samples.out);

  // impossible evidence ends with a message, not a loop
  const std::filesystem::path never = folder.dir / "never.pl";
  { std::ofstream(never) << "0.5::a. evidence(a). evidence(\\+a). query(a).\n"; }
  CliRun impossible = semapCli("prob '" + never.string() + "' --sample 1", SEMAP_PLUGIN_DIR);
  EXPECT_EQ(impossible.rc, 1) << impossible.out;
  EXPECT_THAT(impossible.out, HasSubstr("0 of 1000000 drawn worlds satisfied the evidence"));
}

// Evidence of probability 0 is said at the evidence clauses, with ProbLog2's
// class, whichever backend finds it (audit K: no location before).
TEST(Cli, ImpossibleEvidenceIsSaidWhereItIsWritten) {
  semap::test::PluginFolder folder;
  const std::filesystem::path program = folder.dir / "contra.pl";
  { std::ofstream(program) << "0.3::a.\nevidence(a).\nevidence(a, false).\nquery(a).\n"; }
  for (const std::string how : {"--backend exact", "--backend sampling", "--mpe"}) {
    CliRun r = semapCli("prob '" + program.string() + "' " + how, SEMAP_PLUGIN_DIR);
    EXPECT_EQ(r.rc, 1) << how << r.out;
    EXPECT_THAT(r.out, HasSubstr("contra.pl:2:1: error: plugin '")) << how;
    EXPECT_THAT(r.out, HasSubstr("the evidence has probability 0")) << how;
    EXPECT_THAT(r.out, HasSubstr("(InconsistentEvidenceError)")) << how;
    EXPECT_THAT(r.out, HasSubstr("contra.pl:3:1: note: evidence given here")) << how;
  }
}

// Evidence too unlikely for the sampler (none of its worlds meets it) is
// said at the evidence clause it names (before 2026-12-25: no location).
TEST(Cli, EvidenceTooUnlikelyToSampleIsSaidWhereItIsWritten) {
  semap::test::PluginFolder folder;
  const std::filesystem::path program = folder.dir / "rare.pl";
  {
    std::ofstream(program) << "0.5::b.\n0.0001::a.\n0.0001::c.\nq :- a.\nq :- c.\nevidence(b).\nevidence(q).\n"
                              "query(b).\n";
  }
  CliRun r = semapCli("prob '" + program.string() +
                          "' --backend sampling --samples 64 --set inference.method=likelihood "
                          "--set inference.max_growth=1",
                      SEMAP_PLUGIN_DIR);
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("rare.pl:7:1: error: plugin 'sampling': sampling inference: none of 64 sampled "
                               "worlds satisfied the evidence (evidence(q,true)"));
  EXPECT_THAT(r.out, HasSubstr("(PrecisionError)"));
  EXPECT_THAT(r.out, HasSubstr("rare.pl:6:1: note: evidence given here"));
}

// DTProbLog (`problog dt`): the decisions of highest expected utility; every
// assignment for a few decisions, coordinate ascent for many; a decision
// outside --dt is an error at its line.
TEST(Cli, ProbDtFindsTheDecisionsOfHighestExpectedUtility) {
  semap::test::PluginFolder folder;
  const std::filesystem::path program = folder.dir / "umbrella.pl";
  {
    std::ofstream(program) << "0.3::rain.\n0.5::wind.\n?::umbrella.\n?::raincoat.\n"
                              "broken_umbrella :- umbrella, rain, wind.\n"
                              "dry :- rain, raincoat.\ndry :- rain, umbrella, \\+broken_umbrella.\ndry :- \\+rain.\n"
                              "utility(broken_umbrella, -40).\nutility(raincoat, -20).\nutility(umbrella, -2).\n"
                              "utility(dry, 60).\n";
  }
  const std::string cli = "SEMAP_PLUGIN_PATH='" SEMAP_PLUGIN_DIR "' '" SEMAP_CLI "' prob ";
  // umbrella only: 60 * (0.7 + 0.3 * 0.5) - 40 * 0.15 - 2 = 43
  CliRun dt = shell(cli + "'" + program.string() + "' --dt 2>&1");
  EXPECT_EQ(dt.rc, 0) << dt.out;
  EXPECT_EQ(dt.out, "umbrella:\t1\nraincoat:\t0\nSCORE: 43\n");
  CliRun json = shell(cli + "'" + program.string() + "' --dt --json 2>/dev/null");
  ASSERT_EQ(json.rc, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_NEAR(j.at("score").get<double>(), 43.0, 1e-9);
  EXPECT_EQ(j.at("evaluations"), 4);
  CliRun plain = shell(cli + "'" + program.string() + "' 2>&1");
  EXPECT_EQ(plain.rc, 1) << plain.out;
  EXPECT_THAT(plain.out, HasSubstr("umbrella.pl:3:1: error: '?::umbrella' is a decision (DTProbLog)"));

  // 17 decisions: a local search, which finds the optimum of independent ones
  const std::filesystem::path many = folder.dir / "many.pl";
  {
    std::ofstream out(many);
    for (int i = 1; i <= 17; ++i) out << "?::d" << i << ".\nutility(d" << i << ", " << (i % 2 ? 1 : -1) << ").\n";
  }
  CliRun local = shell(cli + "'" + many.string() + "' --dt 2>&1");
  EXPECT_EQ(local.rc, 0) << local.out;
  EXPECT_THAT(local.out, HasSubstr("a local optimum by flipping one decision at a time"));
  EXPECT_THAT(local.out, HasSubstr("d1:\t1\nd2:\t0\n"));
  EXPECT_THAT(local.out, HasSubstr("SCORE: 9\n"));
  // --search (ProbLog2's -s): every assignment of the 17, or a local search on the two
  CliRun all = shell(cli + "'" + many.string() + "' --dt --search exhaustive --json 2>/dev/null");
  ASSERT_EQ(all.rc, 0) << all.out;
  const auto every = nlohmann::json::parse(all.out);
  EXPECT_EQ(every.at("search"), "exhaustive");
  EXPECT_EQ(every.at("evaluations"), 1 << 17);
  EXPECT_NEAR(every.at("score").get<double>(), 9.0, 1e-9);
  CliRun flips = shell(cli + "'" + program.string() + "' --dt --search local --json 2>/dev/null");
  ASSERT_EQ(flips.rc, 0) << flips.out;
  const auto flipped = nlohmann::json::parse(flips.out);
  EXPECT_EQ(flipped.at("search"), "local");
  EXPECT_NEAR(flipped.at("score").get<double>(), 43.0, 1e-9);
  EXPECT_EQ(shell(cli + "'" + program.string() + "' --dt --search everything 2>&1").rc, 2);
  EXPECT_EQ(shell(cli + "'" + program.string() + "' --search local 2>&1").rc, 2) << "--search needs --dt";
}

// DTProbLog's non-ground decisions and utility rules, as in its viral
// marketing example: `?::marketed(P) :- person(P).` is one decision per
// person, `utility(buys(P), 10) :- person(P).` one utility per person.
TEST(Cli, ProbDtGroundsDecisionAndUtilityRules) {
  semap::test::PluginFolder folder;
  auto write = [&](const std::string& name, const std::string& text) {
    const std::filesystem::path path = folder.dir / name;
    std::ofstream(path) << text;
    return path.string();
  };
  const std::string cli = "SEMAP_PLUGIN_PATH='" SEMAP_PLUGIN_DIR "' '" SEMAP_CLI "' prob ";
  const std::string market = write("market.pl",
                                   "person(a). person(b). person(c).\n"
                                   "?::marketed(P) :- person(P).\n"
                                   "?::advertise(P) :- person(P), P == c.\n"
                                   "0.5::buy_from_marketing(_).\n"
                                   "buys(X) :- marketed(X), buy_from_marketing(X).\n"
                                   "buys(b) :- buys(a).\n"
                                   "utility(buys(P), 10) :- person(P).\n"
                                   "utility(marketed(P), -4) :- person(P).\n");
  // a alone: 10 (0.5 + 0.5) - 4 = 6, b adds 10 (0.75 - 0.5) - 4 < 0, c adds 10 * 0.5 - 4 = 1
  CliRun dt = shell(cli + "'" + market + "' --dt 2>&1");
  EXPECT_EQ(dt.rc, 0) << dt.out;
  EXPECT_EQ(dt.out, "marketed(a):\t1\nmarketed(b):\t0\nmarketed(c):\t1\nadvertise(c):\t0\nSCORE: 7\n");
  CliRun json = shell(cli + "'" + market + "' --dt --json 2>/dev/null");
  ASSERT_EQ(json.rc, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j.at("evaluations"), 16);
  ASSERT_EQ(j.at("decisions").size(), 4u);
  EXPECT_TRUE(j.at("decisions")[2].at("relevant").get<bool>());
  EXPECT_FALSE(j.at("decisions")[3].at("relevant").get<bool>()) << "no utility depends on advertise(c)";

  // each refused with exit 1 and these words
  auto refuses = [&](const std::string& name, const std::string& text, const std::vector<std::string>& says) {
    CliRun r = shell(cli + "'" + write(name, text) + "' --dt 2>&1");
    EXPECT_EQ(r.rc, 1) << name << ": " << r.out;
    for (const auto& s : says) EXPECT_THAT(r.out, HasSubstr(s)) << name;
    return r;
  };
  refuses("unbound.pl", "?::m(P).\nutility(m(a), 1).\n",
          {"unbound.pl:1:1: error: a decision '?::m(X0)' has variables and no body"});
  refuses("extra.pl", "e(a, b).\n?::m(P) :- e(P, Q).\nutility(m(a), 1).\n",
          {"extra.pl:2:1: error: the body of the decision '?::m(X0)' has variables that its head does not"});
  refuses("lottery.pl", "0.4::q.\n?::d.\nutility(d, -1).\nutility(x, 2) :- q.\n",
          {"lottery.pl:4:1: error: --dt: the utility utility(x,2) does not hold for certain"});
  const std::string head = "p(1).\n?::d(X) :- p(X).\n";
  refuses("number.pl", head + "utility(X, 5) :- p(X).\n",
          {"number.pl:3:1: error: --dt: the utility utility(1,5) does not score an atom"});
  refuses("unvalued.pl", head + "utility(d(X), V) :- p(X).\n",
          {"unvalued.pl:3:1: error: --dt: the utility utility(d(1),X0) has no number for its value"});
  // with several utility rules the error lists them all
  refuses("several.pl", head + "utility(d(1), 2).\nutility(d(X), 1) :- p(X).\nutility(e(X), V) :- p(X).\n",
          {"several.pl: error: --dt (from one of the utility rules at 4:1, 5:1): the utility utility(e(1),"});
  const CliRun huge = refuses("huge.pl", "?::d.\nutility(d, 1e308).\nutility(d, 1.5e308).\n",
                              {"huge.pl: --dt: the expected utility of an assignment is inf"});
  EXPECT_THAT(huge.out, Not(HasSubstr("SCORE")));
  CliRun computed =
      shell(cli + "'" + write("computed.pl", head + "utility(d(X), V) :- p(X), V is X * 2.5.\n") + "' --dt 2>&1");
  EXPECT_EQ(computed.rc, 0) << computed.out;
  EXPECT_EQ(computed.out, "d(1):\t1\nSCORE: 2.5\n");
}

namespace {
std::string slurp(const std::filesystem::path& file);
}  // namespace

// ProbLog2's lfi (`problog lfi model examples -O learnt`): the t(...)
// parameters learnt from examples, the log-likelihood, the learnt model
TEST(Cli, ProbLfiLearnsTheParametersFromExamples) {
  semap::test::PluginFolder folder;
  const std::filesystem::path model = folder.dir / "coins.pl", examples = folder.dir / "coins.ev",
                              learnt = folder.dir / "learnt.pl";
  { std::ofstream(model) << "coin(c1). coin(c2).\nt(_)::heads(C) :- coin(C).\nt(0.5)::fair.\n"; }
  {
    std::ofstream(examples) << "evidence(heads(c1)). evidence(heads(c2), false).\n---\nevidence(heads(c1)).\n"
                               "evidence(fair, false).\n---\n";
  }
  const std::string cli = "SEMAP_PLUGIN_PATH='" SEMAP_PLUGIN_DIR "' '" SEMAP_CLI "' prob '" + model.string() + "' ";
  CliRun r = shell(cli + "--lfi '" + examples.string() + "' -O '" + learnt.string() + "' 2>&1");
  EXPECT_EQ(r.rc, 0) << r.out;
  // heads: 2 of 3 tosses; fair: false in the one example that says
  EXPECT_THAT(r.out, HasSubstr("t(_)::heads(C):\t0.6666666667\nt(0.5)::fair:\t0\n"));
  EXPECT_THAT(r.out, HasSubstr("% log-likelihood: -1.909542505 (2 examples, "));
  EXPECT_THAT(slurp(learnt), HasSubstr("(0.6666666666666666 :: heads(V1)) :- coin(V1).\n0.0 :: fair.\n"));
  // lfi's default compiler is the d-DNNF; the run config's OBDD learns the same
  CliRun obdd = shell("SEMAP_PLUGIN_PATH='" SEMAP_PLUGIN_DIR "' '" SEMAP_CLI "' --set inference.compiler=obdd prob '" +
                      model.string() + "' --lfi '" + examples.string() + "' 2>&1");
  EXPECT_EQ(obdd.rc, 0) << obdd.out;
  EXPECT_EQ(obdd.out, r.out);
  CliRun json = shell(cli + "--lfi '" + examples.string() + "' --json 2>/dev/null");
  ASSERT_EQ(json.rc, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j.at("task"), "lfi");
  EXPECT_EQ(j.at("examples"), 2);
  EXPECT_TRUE(j.at("converged").get<bool>());
  EXPECT_EQ(j.at("weights").at(0).at("line"), 2);
  EXPECT_NEAR(j.at("weights").at(0).at("value").get<double>(), 2.0 / 3.0, 1e-12);

  CliRun plain = shell(cli + "2>&1");
  EXPECT_EQ(plain.rc, 1) << plain.out;
  EXPECT_THAT(plain.out, HasSubstr("coins.pl:2:1: error: 't(_)::heads(C)' is a learnable probability"));
  for (const std::string bad : {"--lfi-iterations 0", "--lfi-iterations -1", "--lfi-iterations 18446744073709551616",
                                "--lfi-delta -1", "--lfi-delta inf", "--lfi-delta nan"}) {
    CliRun r2 = shell(cli + "--lfi '" + examples.string() + "' " + bad + " 2>&1");
    EXPECT_EQ(r2.rc, 2) << bad << ": " << r2.out;  // a flag's value out of range is bad usage
  }
  CliRun overwrite = shell(cli + "--lfi '" + examples.string() + "' -O '" + model.string() + "' 2>&1");
  EXPECT_EQ(overwrite.rc, 1) << overwrite.out;
  EXPECT_THAT(slurp(model), HasSubstr("t(_)::heads(C) :- coin(C)."));  // the model is left as it was
  // parameters written alike are told apart by their line
  const std::filesystem::path twice = folder.dir / "twice.pl";
  { std::ofstream(twice) << "t(_)::a.\nt(_)::a.\n"; }
  CliRun sameFacts = shell("printf 'evidence(a).\\n' > '" + (folder.dir / "a.ev").string() +
                           "'; SEMAP_PLUGIN_PATH='" SEMAP_PLUGIN_DIR "' '" SEMAP_CLI "' prob '" + twice.string() +
                           "' --lfi '" + (folder.dir / "a.ev").string() + "' 2>&1");
  EXPECT_EQ(sameFacts.rc, 0) << sameFacts.out;
  EXPECT_THAT(sameFacts.out, HasSubstr("t(_)::a (line 1):\t"));
  EXPECT_THAT(sameFacts.out, HasSubstr("t(_)::a (line 2):\t"));
  EXPECT_THAT(sameFacts.out, HasSubstr("(1 example, "));
  const std::filesystem::path bad = folder.dir / "bad.ev";
  { std::ofstream(bad) << "evidence(heads(c1)).\n---\nheads(c2).\n"; }
  CliRun badExamples = shell(cli + "--lfi '" + bad.string() + "' 2>&1");
  EXPECT_EQ(badExamples.rc, 1) << badExamples.out;
  EXPECT_THAT(badExamples.out, HasSubstr("bad.ev:3:1: error: an example holds evidence"));
  CliRun stopped = shell(cli + "--lfi '" + examples.string() + "' --lfi-iterations 1 2>&1");
  EXPECT_EQ(stopped.rc, 0) << stopped.out;
  EXPECT_THAT(stopped.out, HasSubstr("lfi: stopped after 1 iteration (--lfi-iterations)"));
}

namespace {

std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(Cli, PluginsCheckFailsForAManifestWithoutItsLibrary) {
  semap::test::PluginFolder folder;
  std::filesystem::copy_file(folder.dir / "libsemap-fixture.json", folder.dir / "libsemap-gone.json");
  const std::string orphan = (folder.dir / "libsemap-gone.json").string();
  CliRun list = semapCli("plugins", folder.dir.string());
  EXPECT_EQ(list.rc, 0) << list.out;  // listing still works, and warns
  EXPECT_THAT(list.out, HasSubstr(orphan + ": a plugin manifest without its library libsemap-gone.so"));
  CliRun check = semapCli("plugins --check", folder.dir.string());
  EXPECT_EQ(check.rc, 3) << check.out;
  EXPECT_THAT(check.out, HasSubstr(orphan + ": a plugin manifest without its library libsemap-gone.so"));
  EXPECT_THAT(check.out, HasSubstr("could not be checked"));
}

TEST(Cli, PluginsCheckSaysWhyALibraryWithoutManifestIsUnusable) {
  semap::test::PluginFolder folder;
  std::filesystem::copy_file(semap::test::fixture("old-abi"), folder.dir / "libsemap-old.so");
  std::filesystem::copy_file(semap::test::fixture("not-a-library"), folder.dir / "libsemap-text.so");
  const std::string old = (folder.dir / "libsemap-old.so").string();
  CliRun check = semapCli("plugins --check --category solver", folder.dir.string());
  EXPECT_EQ(check.rc, 3) << check.out;
  EXPECT_THAT(check.out, HasSubstr(old + ": no manifest libsemap-old.json beside it"));
  EXPECT_THAT(check.out, HasSubstr("was built for plugin ABI 1, this kernel has ABI 2"));
  EXPECT_THAT(check.out, HasSubstr("libsemap-text.so: is not a loadable shared library"));
  EXPECT_EQ(semapCli("plugins", folder.dir.string()).rc, 0);
}

TEST(Cli, PluginsCheckFindsAStaleManifest) {
  semap::test::PluginFolder folder;
  const std::filesystem::path json = folder.dir / "libsemap-fixture.json";
  std::string text = slurp(json);
  text.replace(text.find("\"default\": 42"), std::string("\"default\": 42").size(), "\"default\": 43");
  std::ofstream(json) << text;
  CliRun check = semapCli("plugins --check", folder.dir.string());
  EXPECT_EQ(check.rc, 3) << check.out;
  EXPECT_THAT(check.out, HasSubstr("refused: " + json.string() + ": the manifest of solver plugin 'fixture' is stale"));
}

TEST(Cli, PluginsListsAShadowedPluginOfTheSameName) {
  semap::test::PluginFolder first, second;
  CliRun r = semapCli("plugins --check", first.dir.string() + ":" + second.dir.string());
  EXPECT_EQ(r.rc, 0) << r.out;  // the documented order decides; not an error
  EXPECT_THAT(r.out, HasSubstr("library:      " + (first.dir / "libsemap-fixture.so").string()));
  EXPECT_THAT(r.out, HasSubstr("shadows:      " + (second.dir / "libsemap-fixture.so").string()));
}

TEST(Cli, APluginThrowingANonStandardExceptionIsReportedNotFatal) {
  semap::test::PluginFolder folder;
  const std::filesystem::path dir = folder.dir / "throwing";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(semap::test::fixture("info-throws"), dir / "libsemap-fixture.so");
  std::filesystem::copy_file(folder.dir / "libsemap-fixture.json", dir / "libsemap-fixture.json");
  CliRun check = semapCli("plugins --check", dir.string());
  EXPECT_EQ(check.rc, 3) << check.out;
  EXPECT_THAT(check.out, HasSubstr("not a std::exception"));
  const std::filesystem::path model = writeTwoStatePomdp(folder.dir);
  CliRun solve = semapCli("solve '" + model.string() + "' --solver fixture", dir.string());
  EXPECT_EQ(solve.rc, 3) << solve.out;
  EXPECT_THAT(solve.out, HasSubstr("plugin 'fixture': info(), capabilities() or parameters() threw"));
  std::string cmd = "'" SEMAP_MANIFEST_TOOL "' '" + (dir / "libsemap-fixture.so").string() + "' 2>&1";
  int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status)) << "semap-manifest was killed by a signal";
  EXPECT_EQ(WEXITSTATUS(status), 1);
}

// semap_add_plugin passes its CATEGORY and NAME to semap-manifest, which
// refuses a descriptor that says otherwise (audit T: NAME zone gave
// libsemap-zone.so listed as 'radius', and CATEGORY was not read at all).
TEST(Cli, TheManifestToolHoldsAPluginToItsBuildsNameAndCategory) {
  semap::test::PluginFolder folder;  // holds the fixture solver 'fixture' and its manifest
  const std::string lib = "'" + (folder.dir / "libsemap-fixture.so").string() + "'";
  CliRun right = shell("'" SEMAP_MANIFEST_TOOL "' " + lib + " --category solver --name fixture 2>&1");
  EXPECT_EQ(right.rc, 0) << right.out;
  CliRun name = shell("'" SEMAP_MANIFEST_TOOL "' " + lib + " --category solver --name zone 2>&1");
  EXPECT_EQ(name.rc, 1) << name.out;
  EXPECT_THAT(name.out, HasSubstr("semap_add_plugin says solver plugin 'zone', the plugin's descriptor "
                                  "(SEMAP_EXPORT_PLUGIN) solver plugin 'fixture'; make them agree"));
  CliRun category = shell("'" SEMAP_MANIFEST_TOOL "' " + lib + " --category partitioner --name fixture 2>&1");
  EXPECT_EQ(category.rc, 1) << category.out;
  EXPECT_THAT(category.out, HasSubstr("says partitioner plugin 'fixture'"));
  CliRun help = shell("'" SEMAP_MANIFEST_TOOL "' --help 2>&1");
  EXPECT_EQ(help.rc, 0) << help.out;
  EXPECT_THAT(help.out, HasSubstr("usage: semap-manifest PLUGIN.so"));
  EXPECT_EQ(shell("'" SEMAP_MANIFEST_TOOL "' 2>&1").rc, 2);
}

TEST(Cli, CompileWithASamplingBackendFollowsTheSeed) {
  // the detection tables of the models are sampled: on the seed of --seed, as
  // in `semap run` (the backend ran on seed 0 whatever --seed said)
  semap::test::PluginFolder folder;
  auto kitchen = [&](int seed) {
    const std::string out = (folder.dir / ("s" + std::to_string(seed))).string();
    CliRun r = semapCli("--seed " + std::to_string(seed) + " compile '" + std::string(SEMAP_SOURCE_DIR) +
                            "/examples/apartment/static.world' --inference sampling --emit pomdp --out '" + out + "'",
                        SEMAP_PLUGIN_DIR);
    EXPECT_EQ(r.rc, 0) << r.out;
    EXPECT_THAT(r.out, HasSubstr("seed: " + std::to_string(seed)));
    std::ifstream in(out + "/static-kitchen.pomdp");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  const std::string one = kitchen(1);
  ASSERT_FALSE(one.empty());
  EXPECT_NE(kitchen(2), one);
}

TEST(Cli, AKernelErrorInsideAPluginNamesThePlugin) {
  // a kernel helper misused inside solve() is the plugin's bug (exit code 3);
  // a ModelError is about the model (exit code 1); both name the plugin
  semap::test::PluginFolder folder;
  const std::filesystem::path model = writeTwoStatePomdp(folder.dir);
  CliRun misuse =
      semapCli("--set solver.fail=misuse solve '" + model.string() + "' --solver fixture", folder.dir.string());
  EXPECT_EQ(misuse.rc, 3) << misuse.out;
  EXPECT_THAT(misuse.out,
              HasSubstr("semap: error: plugin 'fixture': solve() threw semap::Error: policy: alpha vector 0"));
  CliRun model1 =
      semapCli("--set solver.fail=model solve '" + model.string() + "' --solver fixture", folder.dir.string());
  EXPECT_EQ(model1.rc, 1) << model1.out;
  EXPECT_THAT(model1.out, HasSubstr("semap: error: plugin 'fixture': observation has probability zero"));
  // in a run, the error says which partition's solve failed
  const std::string path = folder.dir.string() + ":" + SEMAP_PLUGIN_DIR;
  CliRun run = semapCli("--config '" + std::string(SEMAP_SOURCE_DIR) +
                            "/examples/apartment/quick.toml' --set solver.name=fixture --set solver.fail=misuse run '" +
                            SEMAP_SOURCE_DIR + "/examples/apartment/static.world' --no-plots --quiet --out '" +
                            (folder.dir / "run").string() + "'",
                        path);
  EXPECT_EQ(run.rc, 3) << run.out;
  EXPECT_THAT(run.out, HasSubstr("semap: error: while solving partition '"));
  EXPECT_THAT(run.out, HasSubstr("': plugin 'fixture': solve() threw semap::Error: policy: alpha vector 0"));
}

TEST(Cli, SolveGivesASolverWithoutInformationRewardsTheFlattenedRoom) {
  // a compiled room (.pomdpx with IR ActionVars) solved by the fixture, which
  // does not declare informationRewards: it solves the joint-action model
  semap::test::PluginFolder folder;
  const std::string path = folder.dir.string() + ":" + SEMAP_PLUGIN_DIR;
  const std::string out = (folder.dir / "rooms").string();
  CliRun compile = semapCli("compile '" + std::string(SEMAP_SOURCE_DIR) +
                                "/examples/apartment/static.world' --emit pomdpx --out '" + out + "'",
                            path);
  ASSERT_EQ(compile.rc, 0) << compile.out;
  const std::string room = out + "/static-kitchen.pomdpx";
  const semap::pomdp::Model ir = semap::pomdp::readModelFile(room);
  ASSERT_TRUE(ir.hasInformationRewards());
  const int joint = semap::pomdp::flattenInformationRewards(ir).numActions();
  ASSERT_GT(joint, ir.numActions());
  const std::string policy = (folder.dir / "kitchen.policy").string();
  CliRun solve = semapCli(
      "--log-level info --set solver.policy=rewards solve '" + room + "' --solver fixture --json -o '" + policy + "'",
      path);
  ASSERT_EQ(solve.rc, 0) << solve.out;
  EXPECT_THAT(solve.out, HasSubstr("does not declare informationRewards: solving the flattened model"));
  EXPECT_THAT(solve.out, HasSubstr("\"alpha_vectors\":" + std::to_string(joint) + ","));
  std::ifstream in(policy);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, HasSubstr("irChoices=\""));  // split back into domain action + IR choices
}

TEST(Cli, StatsColumnsStayAlignedForLongPartitionNames) {
  semap::test::PluginFolder folder;
  const std::filesystem::path apartment = std::filesystem::path(SEMAP_SOURCE_DIR) / "examples/apartment";
  for (const char* f : {"layout.world", "equipment.world"}) std::filesystem::copy_file(apartment / f, folder.dir / f);
  std::string house = slurp(apartment / "house.world");
  house.replace(house.find("partitions by rooms"), std::string("partitions by rooms").size(),
                "partition the_whole_kitchen_and_dining_area { kitchen_table, kitchen_cabinet, dining_table }\n"
                "partition living { coffee_table, sideboard, bookshelf }\n"
                "partition sleeping { bed, night_stand }\n");
  const std::filesystem::path world = folder.dir / "long.world";
  std::ofstream(world) << house;
  CliRun r = semapCli("stats '" + world.string() + "'", SEMAP_PLUGIN_DIR);
  ASSERT_EQ(r.rc, 0) << r.out;
  // every row of the table ends at the same column, the header's
  std::istringstream lines(r.out);
  std::string line;
  size_t width = 0;
  int rows = 0;
  bool inTable = false;
  while (std::getline(lines, line)) {
    if (line.rfind("partition ", 0) == 0) inTable = true;
    if (!inTable || line.empty()) {
      if (inTable) break;
      continue;
    }
    if (line.find_first_not_of('-') == std::string::npos) continue;  // the rule
    if (width == 0) width = line.size();
    EXPECT_EQ(line.size(), width) << r.out;
    ++rows;
  }
  EXPECT_EQ(rows, 5) << r.out;  // header, three partitions, the whole house
  EXPECT_THAT(r.out, HasSubstr("the_whole_kitchen_and_dining_area "));
}

// A partitioner name in the world file that no plugin has is bad input at
// its `partitions by` (exit 1, file:line:col, did you mean), like the same
// typo on the command line; it was exit 3 without a location.
TEST(Cli, AnUnknownPartitionerInTheWorldFileIsLocated) {
  semap::test::PluginFolder folder;
  const std::filesystem::path apartment = std::filesystem::path(SEMAP_SOURCE_DIR) / "examples/apartment";
  for (const char* f : {"layout.world", "equipment.world"}) std::filesystem::copy_file(apartment / f, folder.dir / f);
  std::string house = slurp(apartment / "house.world");
  const size_t at = house.find("partitions by rooms");
  ASSERT_NE(at, std::string::npos);
  house.replace(at, std::string("partitions by rooms").size(), "partitions by romms");
  const std::filesystem::path world = folder.dir / "typo.world";
  std::ofstream(world) << house;
  const int line = 1 + static_cast<int>(std::count(house.begin(), house.begin() + static_cast<long>(at), '\n'));
  CliRun r = semapCli("stats '" + world.string() + "'", SEMAP_PLUGIN_DIR);
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("typo.world:" + std::to_string(line) + ":"));
  EXPECT_THAT(r.out, HasSubstr("did you mean 'rooms'"));
}

TEST(Cli, ALibraryWithoutManifestIsWarnedAboutOncePerCommand) {
  // solve scans the plugin folders twice (the run configuration, then the
  // solver it loads): the warning must not be printed twice
  semap::test::PluginFolder folder;
  std::filesystem::copy_file(semap::test::fixture("good"), folder.dir / "libsemap-stray.so");
  const std::filesystem::path model = writeTwoStatePomdp(folder.dir);
  CliRun r = semapCli("solve '" + model.string() + "' --solver fixture", folder.dir.string());
  EXPECT_EQ(r.rc, 0) << r.out;
  size_t count = 0;
  for (size_t at = r.out.find("no manifest"); at != std::string::npos; at = r.out.find("no manifest", at + 1)) ++count;
  EXPECT_EQ(count, 1u) << r.out;
}

TEST(Cli, CheckAcceptsAManifestStaleOnlyInTheKernelPatchNumber) {
  // abi-policy.md allows a patch difference; --check said "refused" while every command loaded it
  semap::test::PluginFolder folder;
  const auto json = folder.dir / "libsemap-fixture.json";
  semap::PluginManifest m = semap::readManifest(json);
  const std::string ours = m.kernelVersion;
  m.kernelVersion = ours.substr(0, ours.rfind('.')) + ".99";
  semap::writeManifest(m, json);
  CliRun r = semapCli("plugins --category solver --check", folder.dir.string());
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("load check:   ok (loaded; note: the manifest says kernel version " + m.kernelVersion +
                               ", the library " + ours + ": only the patch number differs"));
}

#ifdef SEMAP_CONFORMANCE_PROGRAM
TEST(Cli, ConformanceFailsAPluginThatSemapRefusesInOneNamedTest) {
  semap::test::PluginFolder folder;
  const std::string run = "SEMAP_CONFORMANCE_DIR='" + folder.dir.string() + "' '" SEMAP_CONFORMANCE_PROGRAM "' ";
  CliRun good = shell(run + "--gtest_filter='ConformanceInventory.*' 2>&1");
  EXPECT_EQ(good.rc, 0) << good.out;
  EXPECT_THAT(good.out, HasSubstr("semap-conformance: the plugins in " + folder.dir.string() + "\n"));
  // without the variable it says whose plugins it checks; a folder that is not there fails
  CliRun own = shell("env -u SEMAP_CONFORMANCE_DIR '" SEMAP_CONFORMANCE_PROGRAM
                     "' --gtest_filter='ConformanceInventory.*' 2>&1");
  EXPECT_THAT(own.out, HasSubstr("(semap's own; set SEMAP_CONFORMANCE_DIR=<your plugin folder> to test yours)"));
  CliRun missing = shell("SEMAP_CONFORMANCE_DIR=/no/such/folder '" SEMAP_CONFORMANCE_PROGRAM
                         "' --gtest_filter='ConformanceInventory.*' 2>&1");
  EXPECT_NE(missing.rc, 0) << missing.out;
  EXPECT_THAT(missing.out, HasSubstr("/no/such/folder is not a folder (SEMAP_CONFORMANCE_DIR)"));
  // the parameterised tests are named by their plugin, not by a dump of its bytes
  CliRun list = shell(run + "--gtest_list_tests 2>&1");
  EXPECT_THAT(list.out, HasSubstr("GetParam() = solver plugin 'fixture'\n"));
  EXPECT_THAT(list.out, Not(HasSubstr("-byte object")));
  // a hand-edited manifest: every semap command refuses the plugin, so must the suite
  const auto json = folder.dir / "libsemap-fixture.json";
  semap::PluginManifest m = semap::readManifest(json);
  m.parameters[2].min = -10.0;
  semap::writeManifest(m, json);
  CliRun stale = shell(run + "2>&1");
  EXPECT_NE(stale.rc, 0) << stale.out;
  EXPECT_THAT(stale.out, HasSubstr("[  FAILED  ] ConformanceInventory.EveryPluginPassesSemapPluginsCheck"));
  EXPECT_THAT(stale.out, HasSubstr("semap plugins --check refuses solver plugin 'fixture', so its conformance tests "
                                   "were not run: "));
  EXPECT_THAT(stale.out, HasSubstr("parameter 'ratio': min -10 in the manifest, 0 in the library"));
  EXPECT_THAT(stale.out, HasSubstr("1 FAILED TEST")) << "one failure, not one per test of the suite";
}
#endif

TEST(Cli, APartitionersRefusalOfAnOverrideNamesTheOverride) {
  const std::string world = SEMAP_SOURCE_DIR "/examples/apartment/static.world";
  CliRun r = semapCli("--set partitioner.name=cluster --set partitioner.max_states=3 stats " + world, SEMAP_PLUGIN_DIR);
  if (r.out.find("no partitioner plugin named 'cluster'") != std::string::npos) GTEST_SKIP() << "cluster not built";
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("--set partitioner.max_states=3: error: cluster: max_states = 3 is below")) << r.out;
}

TEST(Cli, AMisspeltPluginFlagGetsADidYouMean) {
  CliRun r = semapCli("compile " SEMAP_SOURCE_DIR "/examples/apartment/static.world --inference sampl --out /tmp/x",
                      SEMAP_PLUGIN_DIR);
  if (r.out.find("sampling") == std::string::npos) GTEST_SKIP() << "the sampling backend is not built";
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("no inference plugin named 'sampl'"));
  EXPECT_THAT(r.out, HasSubstr("did you mean 'sampling'?"));
}

TEST(Cli, ANameOnlyALibraryWithoutManifestHasIsUnknownAndSaysWhy) {
  // exit-codes.md: an unknown plugin name is bad input (1); the reason used to be only in a warning line
  semap::test::PluginFolder folder;
  std::filesystem::copy_file(semap::test::fixture("good"), folder.dir / "libsemap-stray.so");
  const std::filesystem::path model = writeTwoStatePomdp(folder.dir);
  CliRun r = semapCli("solve '" + model.string() + "' --solver stray", folder.dir.string());
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("--solver stray: error: no solver plugin named 'stray' (available: fixture"));
  EXPECT_THAT(r.out, HasSubstr("); " + (folder.dir / "libsemap-stray.so").string() +
                               ": no manifest libsemap-stray.json beside it"));
}

// A partitioner named in the run configuration replaces the world's own
// partitions, so those are not held against the world: a room too big to
// solve whole (40 placements, 3 objects: 40 x 41^3 states under `rooms`) and
// a room no object may be in are fine when `cluster` or `whole` makes the
// partitions (audit R: `stats`, `compile` and `run` refused them at the
// world's `rooms`). `check` still checks the world as written.
TEST(Cli, AConfiguredPartitionerIsNotHeldToTheWorldsOwnPartitions) {
  semap::test::PluginFolder folder;
  std::string text = "world big\nroom big\nroom empty\ndoor big -- empty at (9, 0)\n";
  for (int i = 0; i < 40; ++i)
    text += "placement p" + std::to_string(i) + " in big at (" + std::to_string(i % 8) + ", " + std::to_string(i / 8) +
            ")\n";
  text += "placement shelf in empty at (20, 20)\n";
  text +=
      "object a kind mug volume 0.3 l only in big\nobject b kind mug volume 0.3 l only in big\n"
      "object c kind mug volume 0.3 l only in big\n";
  text +=
      "robot { start at p0 }\nsensor { detection 0.9\n reference volume 0.1 l }\nobjective information gain\n"
      "scenario s { initially a at p1, b at p2, c at p3\n steps 2 }\n";
  const std::filesystem::path world = folder.dir / "big.world";
  { std::ofstream(world) << text; }
  const std::string file = "'" + world.string() + "'";
  CliRun check = semapCli("check " + file, SEMAP_PLUGIN_DIR);
  EXPECT_EQ(check.rc, 1) << check.out;
  EXPECT_THAT(check.out, HasSubstr("partition 'big' has more than 2000000 joint states"));
  EXPECT_THAT(check.out, HasSubstr("no object may be in partition 'empty'"));
  CliRun stats = semapCli("stats " + file + " --partitioner cluster", SEMAP_PLUGIN_DIR);
  if (stats.out.find("no partitioner plugin named 'cluster'") != std::string::npos) GTEST_SKIP() << "no cluster";
  EXPECT_EQ(stats.rc, 0) << stats.out;  // twelve clusters, the shelf in one of them
  EXPECT_THAT(stats.out, HasSubstr("12 partitions"));
  CliRun run = semapCli("--set partitioner.name=cluster --set solver.timeout=0.5 run " + file + " --out '" +
                            (folder.dir / "run").string() + "' --no-plots --quiet",
                        SEMAP_PLUGIN_DIR);
  EXPECT_EQ(run.rc, 0) << run.out;
  CliRun compiled =
      semapCli("compile " + file + " --partitioner cluster --emit json --out '" + (folder.dir / "out").string() + "'",
               SEMAP_PLUGIN_DIR);
  EXPECT_EQ(compiled.rc, 0) << compiled.out;
}

// A flag's value outside its range or choices is a usage error (exit 2), the
// count flags' -1 included: CLI11 read it as 2^64 - 1, which turned the
// grounding guard off (audit R).
TEST(Cli, CountFlagsAndCategoriesOutOfRangeAreUsageErrors) {
  semap::test::PluginFolder folder;
  const std::string program = (folder.dir / "coin.pl").string();
  { std::ofstream(program) << "0.5::a.\nquery(a).\n"; }
  for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
           {"prob '" + program + "' --max-answers -1", "--max-answers: must be a whole number >= 1"},
           {"prob '" + program + "' --max-answers 0", "--max-answers: must be a whole number >= 1"},
           {"prob '" + program + "' --max-answers 99999999999999999999", "must be at most 18446744073709551615"},
           {"plugins --category foo", "unknown plugin category 'foo'"},
           {"plugins --category solvers", "did you mean 'solver'?"}}) {
    CliRun r = semapCli(args, SEMAP_PLUGIN_DIR);
    EXPECT_EQ(r.rc, 2) << args << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(says)) << args;
  }
  EXPECT_EQ(semapCli("prob '" + program + "' --max-answers 100000", SEMAP_PLUGIN_DIR).rc, 0);
}

// A SEMAP_PLUGIN_PATH entry that is no folder (a typo, the .so itself) is
// said beside "no plugin named ...", and warned about by `semap plugins`,
// with the folders searched (audit T: only "no plugin named 'radius'").
TEST(Cli, ASearchPathEntryThatIsNoFolderIsSaid) {
  semap::test::PluginFolder folder;
  const std::string missing = (folder.dir / "biuld" / "plugins").string();
  const std::string file = (folder.dir / "libsemap-fixture.so").string();
  const std::string path = std::string(SEMAP_PLUGIN_DIR) + ":" + missing + ":" + file;
  CliRun r = semapCli("stats " SEMAP_SOURCE_DIR "/examples/apartment/static.world --partitioner radius", path);
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("no partitioner plugin named 'radius'"));
  EXPECT_THAT(r.out, HasSubstr("; searched " SEMAP_PLUGIN_DIR));
  EXPECT_THAT(r.out, HasSubstr("SEMAP_PLUGIN_PATH names " + missing + ", which does not exist"));
  EXPECT_THAT(r.out, HasSubstr("SEMAP_PLUGIN_PATH names " + file + ", which is not a folder"));
  CliRun list = semapCli("plugins --category partitioner", path);
  EXPECT_EQ(list.rc, 0) << list.out;
  EXPECT_THAT(list.out, HasSubstr("SEMAP_PLUGIN_PATH names " + missing + ", which does not exist"));
}
