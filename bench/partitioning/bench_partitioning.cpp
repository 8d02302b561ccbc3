// Rooms vs whole: for each house, partition it by rooms and as one whole,
// compile every partition's POMDP-IR and print |S|, the bytes of the models,
// the cost of one point-based backup at b0 (a unit of solver work that does
// not depend on a time budget: the median of --repeats backups against the
// blind value function), and a solve to --precision under --timeout per
// partition: seconds, whether every partition converged, the largest gap at
// b0 left, |Gamma| and the policies' bytes; then the whole/rooms ratios.
// Models larger than --max-states are sized (compile::partitionSize) but not
// built.
//
//   bench_partitioning [--solver sarsop] [--timeout 10] [--precision 0.05] [--objects 2]
//                      [--max-states 20000] [--rooms 4 6 8 12 16]

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "semap/compile/compiler.hpp"
#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "semap/dsl/loader.hpp"
#include "semap/pomdp/backup.hpp"
#include "semap/plugin/loader.hpp"
#include "semap/sim/houses.hpp"
#include "semap/world/partitioning.hpp"

namespace {

using namespace semap;

size_t modelBytes(const pomdp::Model& m) {
  size_t bytes = 0;
  for (const auto& t : m.transition) bytes += static_cast<size_t>(t.nonZeros()) * (sizeof(double) + sizeof(int));
  for (const auto& o : m.observation) bytes += static_cast<size_t>(o.nonZeros()) * (sizeof(double) + sizeof(int));
  bytes += static_cast<size_t>(m.reward.size()) * sizeof(double);
  for (const auto& ir : m.informationRewards)
    for (const auto& r : ir.rewards) bytes += static_cast<size_t>(r.size()) * sizeof(double);
  return bytes;
}

struct Row {
  std::string house;
  int rooms = 0;
  std::string partitioning;
  size_t partitions = 0;
  size_t maxStates = 0;
  size_t sumStates = 0;
  size_t modelBytes = 0;
  size_t alphaVectors = 0;
  size_t policyBytes = 0;
  double solveSeconds = 0;
  double backupMs = 0;   ///< one backup at b0 of every partition, summed
  double worstGap = 0;   ///< largest upper - lower at b0 over the partitions (solvers with an upper bound)
  bool solved = true;
  std::string note;
};

Row measure(const std::string& house, const world::WorldModel& w, const std::string& partitioning,
            const std::vector<world::Partition>& parts, const std::string& solverName, double timeout,
            double precision, int repeats, size_t maxStates) {
  Row row;
  row.house = house;
  row.rooms = static_cast<int>(w.rooms.size());
  row.partitioning = partitioning;
  row.partitions = parts.size();
  for (const auto& p : parts) {
    const auto size = compile::partitionSize(w, p);
    row.maxStates = std::max(row.maxStates, size.states);
    row.sumStates += size.states;
  }
  if (row.maxStates > maxStates) {
    row.solved = false;
    row.note = "too large to build";
    return row;
  }
  compile::Compiler compiler(w, loadInferenceBackend("exact"));
  std::vector<compile::CompiledPartition> compiled;
  for (const auto& p : parts) compiled.push_back(compiler.compilePartition(p));
  pomdp::Termination termination;
  termination.timeLimitSeconds = timeout;
  termination.precision = precision;
  bool allConverged = true;
  for (const auto& c : compiled) {
    row.modelBytes += modelBytes(c.model);
    {  // the unit of work: one backup at b0 against the one-vector blind bound
      pomdp::BackupContext context(c.model);
      pomdp::AlphaVector blind;
      blind.values = pomdp::Vector::Constant(c.model.numStates(), c.model.minReward() / (1 - c.model.discount));
      blind.action = 0;
      const std::vector<pomdp::AlphaVector> gamma{blind};
      std::vector<double> ms;
      for (int k = 0; k < repeats; ++k) {
        const auto start = std::chrono::steady_clock::now();
        const auto a = pomdp::backup(context, gamma, c.model.initialBelief);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
        if (a.values.size() != c.model.numStates()) throw Error("backup returned a wrong-sized vector");
      }
      std::nth_element(ms.begin(), ms.begin() + static_cast<long>(ms.size() / 2), ms.end());
      row.backupMs += ms[ms.size() / 2];
    }
    auto solver = loadSolver(solverName);
    const auto result = solver->solve(c.model, c.model.initialBelief, termination, 1);
    row.solveSeconds += result.seconds;
    row.alphaVectors += result.policy.size();
    row.policyBytes += result.policy.size() * static_cast<size_t>(c.model.numStates()) * sizeof(double);
    if (result.upperBound) row.worstGap = std::max(row.worstGap, *result.upperBound - result.lowerBound);
    allConverged &= result.status == pomdp::SolveStatus::Converged;
  }
  row.note = allConverged ? "converged" : "time limit";
  return row;
}

std::string human(size_t bytes) {
  char buf[32];
  if (bytes >= (1u << 20))
    std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / 1048576.0);
  else
    std::snprintf(buf, sizeof buf, "%.1f KiB", bytes / 1024.0);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rooms vs whole: solve time and memory of the partitioning"};
  std::string solverName = "sarsop";
  double timeout = 10.0;
  double precision = 0.05;
  int repeats = 21;
  int objects = 2;
  size_t maxStates = 20000;
  std::vector<int> sizes{4, 6, 8, 12, 16};
  app.add_option("--solver", solverName, "solver plugin")->capture_default_str();
  app.add_option("--timeout", timeout, "seconds per partition's solve")->capture_default_str();
  app.add_option("--precision", precision, "target gap at b0 of each solve")->capture_default_str();
  app.add_option("--repeats", repeats, "backups timed per partition (the median is kept)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--objects", objects, "objects in the generated houses")->capture_default_str();
  app.add_option("--max-states", maxStates, "largest model built and solved")->capture_default_str();
  app.add_option("--rooms", sizes, "generated house sizes")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  parallel::setThreads(1);

  try {
    std::vector<std::pair<std::string, world::WorldModel>> houses;
    {
      DiagnosticSink sink;
      auto w = dsl::loadWorld(std::string(SEMAP_SOURCE_DIR) + "/examples/apartment/static.world", sink);
      if (sink.hasErrors()) {
        sink.render(std::cerr);
        return 1;
      }
      w.partitions.clear();
      houses.emplace_back("apartment", w);
    }
    for (int r : sizes) houses.emplace_back("generated", sim::generatedHouse(r, objects, 7));

    std::printf("solver %s, %.0f s and precision %g per partition, one thread\n", solverName.c_str(), timeout,
                precision);
    std::printf("%-10s %5s %-9s %5s %9s %9s %10s %10s %9s %9s %7s %10s %s\n", "house", "rooms", "partition",
                "parts", "max|S|", "sum|S|", "model", "backup ms", "solve s", "max gap", "|Gamma|", "policy",
                "note");
    for (auto& [name, w] : houses) {
      const Row rooms = measure(name, w, "rooms", world::partitionByRooms(w), solverName, timeout, precision,
                                repeats, maxStates);
      const Row whole = measure(name, w, "whole", world::partitionWhole(w), solverName, timeout, precision,
                                repeats, maxStates);
      for (const Row* r : {&rooms, &whole}) {
        if (r->solved)
          std::printf("%-10s %5d %-9s %5zu %9zu %9zu %10s %10.3f %9.2f %9.3g %7zu %10s %s\n", r->house.c_str(),
                      r->rooms, r->partitioning.c_str(), r->partitions, r->maxStates, r->sumStates,
                      human(r->modelBytes).c_str(), r->backupMs, r->solveSeconds, r->worstGap, r->alphaVectors,
                      human(r->policyBytes).c_str(), r->note.c_str());
        else
          std::printf("%-10s %5d %-9s %5zu %9zu %9zu %10s %10s %9s %9s %7s %10s %s\n", r->house.c_str(), r->rooms,
                      r->partitioning.c_str(), r->partitions, r->maxStates, r->sumStates, "-", "-", "-", "-", "-",
                      "-", r->note.c_str());
      }
      std::printf("%-10s %5s whole/rooms: states x%.1f", "", "",
                  static_cast<double>(whole.sumStates) / static_cast<double>(std::max<size_t>(1, rooms.sumStates)));
      if (whole.solved && rooms.solved && rooms.modelBytes > 0)
        std::printf(", model bytes x%.1f, backup time x%.1f, solve time x%.1f",
                    static_cast<double>(whole.modelBytes) / rooms.modelBytes,
                    whole.backupMs / std::max(1e-9, rooms.backupMs),
                    whole.solveSeconds / std::max(1e-9, rooms.solveSeconds));
      std::printf("\n");
      std::fflush(stdout);
    }
  } catch (const Error& e) {
    std::cerr << "bench_partitioning: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
