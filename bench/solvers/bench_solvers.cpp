// bench_solvers: runs every solver plugin found on every problem of
// shared/benchmarks/pomdp under one time budget and prints, per problem and
// solver, the time, bounds, simulated value with its 95% CI and |Gamma|,
// beside the reference SARSOP values and the published PBVI/Perseus values of
// VALUES.md. A second table shows the factored information-reward speed-up on
// a generated room (3 objects with 4 values each): factored vs the flattened
// joint-action model, same value, time ratio. --dir takes any folder of
// .pomdp and .pomdpx files, for instance the partitions of
// examples/rooms/rooms.world written by `semap compile --emit pomdpx`.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "semap/core/seeder.hpp"
#include "semap/plugin/loader.hpp"
#include "semap/pomdp/backup.hpp"
#include "semap/pomdp/evaluate.hpp"
#include "semap/pomdp/io.hpp"
#include "semap/pomdp/model_file.hpp"
#include "test_models.hpp"

namespace fs = std::filesystem;
using namespace semap;

namespace {

// ---- VALUES.md -----------------------------------------------------------------

struct Reference {
  double budget = 0;
  std::optional<double> lower, upper;
  std::string stopped;
};
struct Published {
  std::string pbvi, perseus, hsvi;
};

std::vector<std::string> splitRow(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  std::getline(ss, cell, '|');  // before the first '|'
  while (std::getline(ss, cell, '|')) {
    const auto b = cell.find_first_not_of(' ');
    const auto e = cell.find_last_not_of(' ');
    cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!cells.empty() && cells.back().empty()) cells.pop_back();
  return cells;
}

std::optional<double> number(std::string text) {
  // VALUES.md writes minus signs as U+2212
  const std::string minus = "\xe2\x88\x92";
  for (size_t p; (p = text.find(minus)) != std::string::npos;) text.replace(p, minus.size(), "-");
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    return used > 0 ? std::optional<double>(v) : std::nullopt;
  } catch (...) {
    return std::nullopt;
  }
}

// The first word of a VALUES.md problem cell: "TagAvoid (Tag)" -> "TagAvoid".
std::string problemKey(const std::string& cell) { return cell.substr(0, cell.find(' ')); }

void readValues(const fs::path& file, std::multimap<std::string, Reference>& refs,
                std::map<std::string, Published>& published) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| ", 0) != 0) continue;
    const auto cells = splitRow(line);
    if (cells.size() == 10) {  // problem | S | A | O | gamma | budget | stopped | LB | UB | |Gamma|
      auto budget = number(cells[5]);
      if (!budget) continue;
      Reference r;
      r.budget = *budget;
      r.stopped = cells[6];
      r.lower = number(cells[7]);
      r.upper = number(cells[8]);
      refs.emplace(problemKey(cells[0]), r);
    } else if (cells.size() == 4 && cells[0] != "problem" && cells[0].find("---") == std::string::npos) {
      Published p{cells[1], cells[2].substr(0, cells[2].find(',')), cells[3]};
      std::string key = cells[0] == "Tag" ? "TagAvoid" : cells[0];
      published[key] = p;
    }
  }
}

// ---- simulation ----------------------------------------------------------------

struct Simulated {
  double mean = 0, ci95 = 0;
};

Simulated simulate(const pomdp::Model& m, const pomdp::Policy& policy, int runs, int horizon, uint64_t seed,
                   const std::vector<char>* endStates) {
  const pomdp::BackupContext ctx(m);
  const pomdp::AlphaMatrix gm(policy.vectors);
  const pomdp::SparseBelief b0(m.initialBelief);
  const Seeder seeder(seed);
  std::vector<double> totals(runs, 0.0);
  parallel::forEach(0, static_cast<size_t>(runs), [&](size_t run) {
    Rng rng = seeder.stream("bench.simulate", run);
    pomdp::SparseBelief b = b0, next;
    std::vector<int> choices;
    int s = pomdp::sampleState(b0, rng);
    double total = 0, discount = 1;
    for (int t = 0; t < horizon; ++t) {
      const int a = policy.vectors[gm.argmax(b)].action;
      double r = m.reward(s, a);
      if (m.hasInformationRewards()) {
        // IR choices are greedy at the current belief (optimal: they have no future effect)
        pomdp::bestInformationChoices(ctx, b, choices);
        for (size_t i = 0; i < choices.size(); ++i)
          if (choices[i] >= 0) r += m.informationRewards[i].rewards[choices[i]][s];
      }
      total += discount * r;
      const int s2 = pomdp::sampleNextState(ctx, s, a, rng);
      const int o = pomdp::sampleObservation(ctx, s2, a, rng);
      if (endStates && (*endStates)[s2]) break;
      if (pomdp::updateBelief(ctx, b, a, o, next) <= 0) break;  // only by rounding
      std::swap(b, next);
      s = s2;
      discount *= m.discount;
    }
    totals[run] = total;
  });
  double mean = 0;
  for (double v : totals) mean += v;
  mean /= runs;
  double var = 0;
  for (double v : totals) var += (v - mean) * (v - mean);
  var /= std::max(1, runs - 1);
  return {mean, 1.96 * std::sqrt(var / runs)};
}

int horizonFor(const pomdp::Model& m) {
  const double range = std::max(1e-9, m.reward.maxCoeff() - m.reward.minCoeff());
  // gamma^H * range / (1 - gamma) < 1e-3
  const double h = std::log(1e-3 * (1 - m.discount) / range) / std::log(m.discount);
  return std::clamp(static_cast<int>(std::ceil(h)), 10, 2000);
}

// ---- plugins -------------------------------------------------------------------

struct LoadedSolver {
  std::string name;
  std::shared_ptr<Solver> solver;
};

// `sets` holds "solver.name=value" overrides of the plugins' parameters.
std::vector<LoadedSolver> loadSolvers(const fs::path& dir, const std::vector<std::string>& only,
                                      const std::vector<std::string>& sets) {
  std::vector<LoadedSolver> result;
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".so" && e.path().filename().string().rfind("libsemap-", 0) == 0)
        files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    try {
      auto solver = std::dynamic_pointer_cast<Solver>(loadPluginFile(f));
      if (!solver) continue;
      const std::string name = solver->info().name;
      if (!only.empty() && std::find(only.begin(), only.end(), name) == only.end()) continue;
      const auto specs = solver->parameters();
      ParamSet params(specs);
      for (const auto& text : sets) {
        const auto dot = text.find('.'), eq = text.find('=');
        if (dot == std::string::npos || eq == std::string::npos || eq < dot)
          throw Error("--set wants solver.name=value, not '" + text + "'");
        if (text.substr(0, dot) != name) continue;
        const std::string key = text.substr(dot + 1, eq - dot - 1);
        const auto spec = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.name == key; });
        if (spec == specs.end()) throw Error(name + " has no parameter '" + key + "'");
        ParamValue value;
        if (auto err = parseParam(*spec, text.substr(eq + 1), value)) throw Error(*err);
        params.set(key, value);
      }
      solver->configure(params);
      result.push_back({name, solver});
    } catch (const std::exception& e) {
      std::cerr << "bench_solvers: skipping " << f.string() << ": " << e.what() << "\n";
    }
  }
  return result;
}

std::string fmtOpt(const std::optional<double>& v, int digits = 4) {
  return v ? fmt::format("{:.{}f}", *v, digits) : std::string("-");
}

// ---- the factored IR speed-up ------------------------------------------------------

void irSpeedup(const std::vector<LoadedSolver>& solvers, double budget, int64_t iterations, int runs, uint64_t seed,
               bool quick) {
  const pomdp::Model factored = semap::testing::roomModel(3, 3);
  const pomdp::Model flat = pomdp::flattenInformationRewards(factored);
  fmt::print("\nFactored information rewards: room with 3 waypoints, 3 objects x 4 values (|S| = {}, |O| = {})\n",
             factored.numStates(), factored.numObservations());
  fmt::print("factored: {} domain actions + 3 IR factors of 5 choices; flattened: {} joint actions\n\n",
             factored.numActions(), flat.numActions());

  // 1. the same backups on the same beliefs against the same value function
  {
    const pomdp::BackupContext fctx(factored), jctx(flat);
    Rng rng = Seeder(seed).stream("bench.ir.beliefs");
    const auto B = pomdp::exploreBeliefs(fctx, pomdp::SparseBelief(factored.initialBelief), quick ? 50 : 200, 40, rng);
    std::vector<pomdp::AlphaVector> gamma{pomdp::minRewardVector(fctx)};
    const int sweeps = quick ? 3 : 6;
    double tf = 0, tj = 0, maxDiff = 0;
    for (int k = 0; k < sweeps; ++k) {
      const pomdp::AlphaMatrix gm(gamma);
      std::vector<double> vf, vj;
      auto t0 = std::chrono::steady_clock::now();
      auto next = pomdp::backupAll(fctx, gm, B, &vf);
      auto t1 = std::chrono::steady_clock::now();
      pomdp::backupAll(jctx, gm, B, &vj);
      auto t2 = std::chrono::steady_clock::now();
      tf += std::chrono::duration<double>(t1 - t0).count();
      tj += std::chrono::duration<double>(t2 - t1).count();
      for (size_t i = 0; i < B.size(); ++i) maxDiff = std::max(maxDiff, std::abs(vf[i] - vj[i]));
      pomdp::removeDuplicateVectors(next);
      gamma = std::move(next);
    }
    const double backups = static_cast<double>(sweeps) * static_cast<double>(B.size());
    fmt::print("point-based backups: {} sweeps over {} beliefs, both forms against the same value function:\n", sweeps,
               B.size());
    fmt::print("{:<12} {:>12} {:>16} {:>14}\n", "form", "seconds", "ms per backup", "time ratio");
    fmt::print("{:<12} {:>12.3f} {:>16.3f} {:>14}\n", "factored", tf, 1e3 * tf / backups, "1.0");
    fmt::print("{:<12} {:>12.3f} {:>16.3f} {:>13.1f}x\n", "flattened", tj, 1e3 * tj / backups, tj / std::max(tf, 1e-9));
    fmt::print("largest difference of the backed-up values: {:.2e}; V(b0) after the sweeps {:.4f}\n\n", maxDiff,
               pomdp::valueAt(gamma, factored.initialBelief));
  }

  // 2. full solves by each plugin that exploits IR factors: the same number of
  // iterations on both forms (their belief sets differ: different random streams)
  fmt::print("full solves, {} iterations each (at most {} s):\n", iterations, budget);
  fmt::print("{:<10} {:<10} {:>9} {:>10} {:>8} {:>12} {:>18} {:>11}\n", "solver", "form", "seconds", "V(b0)", "|Gamma|",
             "status", "simulated", "time ratio");
  for (const auto& ls : solvers) {
    if (!ls.solver->capabilities().informationRewards) continue;
    pomdp::Termination t;
    t.timeLimitSeconds = budget;
    t.precision = 1e-3;
    t.maxIterations = iterations;
    double factoredSeconds = 0;
    for (int form = 0; form < 2; ++form) {
      const pomdp::Model& m = form == 0 ? factored : flat;
      SolveResult r;
      try {
        r = ls.solver->solve(m, m.initialBelief, t, seed);
      } catch (const std::exception& e) {
        fmt::print("{:<10} {:<10} failed: {}\n", ls.name, form == 0 ? "factored" : "flattened", e.what());
        continue;
      }
      const Simulated sim = simulate(m, r.policy, runs, horizonFor(m), seed, nullptr);
      if (form == 0) factoredSeconds = r.seconds;
      fmt::print("{:<10} {:<10} {:>9.2f} {:>10.4f} {:>8} {:>12} {:>10.3f} ± {:<5.3f} {:>10}\n", ls.name,
                 form == 0 ? "factored" : "flattened", r.seconds, r.lowerBound, r.policy.size(),
                 pomdp::toString(r.status), sim.mean, sim.ci95,
                 form == 0 ? std::string("1.0") : fmt::format("{:.1f}x", r.seconds / std::max(factoredSeconds, 1e-9)));
      std::fflush(stdout);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs every solver plugin on the POMDP benchmarks under one time budget"};
  double budget = 10;
  bool quick = false;
  int runs = 1000;
  int threads = 0;
  uint64_t seed = 42;
  std::string dir = std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp";
  std::string pluginDir = SEMAP_PLUGIN_DIR;
  std::vector<std::string> only, problems, sets;
  bool skipIr = false, onlyIr = false, verbose = false;
  int64_t irIterations = 10;
  app.add_option("--budget", budget, "seconds per solve (default 10)");
  app.add_flag("--quick", quick, "1 s per solve, 200 simulated runs, a smaller IR room benchmark");
  app.add_option("--runs", runs, "simulated episodes per policy");
  app.add_option("--threads", threads, "worker threads (0 = all cores, 1 = serial)");
  app.add_option("--seed", seed, "root seed of solves and simulations");
  app.add_option("--dir", dir,
                 "folder of .pomdp / .pomdpx files and VALUES.md (optional: e.g. a world's partitions from "
                 "semap compile --emit pomdpx)");
  app.add_option("--plugins", pluginDir, "folder of solver plugins");
  app.add_option("--solver", only, "only these solvers (repeatable)");
  app.add_option("--problem", problems, "only these problems, by file stem (repeatable)");
  app.add_option("--set", sets, "solver.name=value: a solver parameter (repeatable)");
  app.add_flag("--verbose", verbose, "also print each solver's closing message (beliefs, sweeps, ...)");
  app.add_flag("--no-ir", skipIr, "skip the factored-IR table");
  app.add_flag("--only-ir", onlyIr, "only the factored-IR table");
  app.add_option("--ir-iterations", irIterations, "iterations (sweeps / stages) of each full solve in the IR table");
  CLI11_PARSE(app, argc, argv);
  if (quick) {
    budget = std::min(budget, 1.0);
    runs = std::min(runs, 200);
  }
  parallel::setThreads(threads);

  try {
    const auto solvers = loadSolvers(pluginDir, only, sets);
    if (solvers.empty()) {
      std::cerr << "bench_solvers: no solver plugins in " << pluginDir << "\n";
      return 1;
    }
    fmt::print("semap solver benchmark: budget {} s per solve, {} simulated runs, seed {}, {} threads\n", budget, runs,
               seed, parallel::threads());
    fmt::print("solvers:");
    for (const auto& s : solvers) fmt::print(" {}", s.name);
    fmt::print("\n\n");

    if (!onlyIr) {
      std::multimap<std::string, Reference> refs;
      std::map<std::string, Published> published;
      readValues(fs::path(dir) / "VALUES.md", refs, published);
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(dir)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
        if (e.is_regular_file() && (ext == ".pomdp" || ext == ".pomdpx")) files.push_back(e.path());
      }
      std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
        return fs::file_size(a) < fs::file_size(b);
      });
      fmt::print("{:<15} {:<8} {:>7} {:>10} {:>10} {:>17} {:>17} {:>6} {:>11} | {:>9} {:>9} {:>6} | {:>6} {:>7}\n",
                 "problem", "solver", "seconds", "lower", "upper", "simulated ±95%", "sim@goal ±95%", "|Γ|",
                 "status", "ref LB", "ref UB", "ref s", "PBVI", "Perseus");
      for (const auto& f : files) {
        const std::string stem = pomdp::modelNameFromPath(f.filename().string());
        if (!problems.empty() && std::find(problems.begin(), problems.end(), stem) == problems.end()) continue;
        pomdp::Model m;
        try {
          m = pomdp::readModelFile(f.string());
        } catch (const std::exception& e) {
          fmt::print("{:<15} read failed: {}\n", stem, e.what());
          continue;
        }
        // the reference row with the budget closest to ours
        std::optional<Reference> ref;
        auto range = refs.equal_range(stem);
        for (auto it = range.first; it != range.second; ++it)
          if (!ref || std::abs(it->second.budget - budget) < std::abs(ref->budget - budget)) ref = it->second;
        const auto pub = published.find(stem);
        const bool goalScoring = stem.rfind("hallway", 0) == 0;
        const std::vector<char> goals = goalScoring ? pomdp::goalStates(m) : std::vector<char>{};
        for (const auto& ls : solvers) {
          pomdp::Termination t;
          t.timeLimitSeconds = budget;
          t.precision = 1e-3;
          SolveResult r;
          try {
            r = ls.solver->solve(m, m.initialBelief, t, seed);
          } catch (const std::exception& e) {
            fmt::print("{:<15} {:<8} failed: {}\n", stem, ls.name, e.what());
            continue;
          }
          const Simulated sim = simulate(m, r.policy, runs, horizonFor(m), seed, nullptr);
          std::string goalCell = "-";
          if (goalScoring) {
            const Simulated g = simulate(m, r.policy, runs, horizonFor(m), seed, &goals);
            goalCell = fmt::format("{:.3f} ± {:.3f}", g.mean, g.ci95);
          }
          fmt::print("{:<15} {:<8} {:>7.2f} {:>10.4f} {:>10} {:>17} {:>17} {:>6} {:>11} | {:>9} {:>9} {:>6} | {:>6} {:>7}\n",
                     stem, ls.name, r.seconds, r.lowerBound, fmtOpt(r.upperBound),
                     fmt::format("{:.3f} ± {:.3f}", sim.mean, sim.ci95), goalCell, r.policy.size(),
                     pomdp::toString(r.status), ref ? fmtOpt(ref->lower) : "-", ref ? fmtOpt(ref->upper) : "-",
                     ref ? fmt::format("{:g}", ref->budget) : "-", pub != published.end() ? pub->second.pbvi : "-",
                     pub != published.end() ? pub->second.perseus : "-");
          if (verbose) fmt::print("{:<15} {:<8} {}\n", "", "", r.message);
          std::fflush(stdout);
        }
      }
      fmt::print("\nref LB/UB: the reference SARSOP's bounds at the ref budget (VALUES.md); PBVI/Perseus: their "
                 "papers' values.\nsim@goal: episodes end on reaching a goal (the papers' protocol for hallway).\n");
    }
    if (!skipIr) irSpeedup(solvers, quick ? 20.0 : 120.0, quick ? 3 : irIterations, runs, seed, quick);
  } catch (const std::exception& e) {
    std::cerr << "bench_solvers: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
