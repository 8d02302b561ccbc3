// sarsop_bench: runs the SARSOP engine on the shared .pomdp problems under one
// time budget and prints a table beside the reference SARSOP's 10 s bounds
// (../shared/benchmarks/pomdp/VALUES.md). Not a test: no assertions.
//   sarsop_bench [--time S] [--threads N] [--precision P] [--trace] [--set k=v] [problem ...]

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "sarsop_engine.hpp"
#include "sarsop_models.hpp"
#include "semap/core/parallel.hpp"
#include "semap/pomdp/io.hpp"

using namespace semap;

namespace {
struct Reference {
  double lower, upper, seconds;
};
// The reference SARSOP at a 10 s budget on these machines (VALUES.md).
const std::map<std::string, Reference> kReference = {
    {"tiger.95", {19.3711, 19.3721, 0.01}},       {"paint.95", {3.29358, 3.29456, 0.03}},
    {"stand-tiger.95", {50.3772, 50.3779, 0.03}}, {"parr95.95", {7.20012, 7.20104, 0.01}},
    {"shuttle.95", {32.889, 32.8897, 0.01}},      {"4x3.95", {1.88988, 1.89085, 0.51}},
    {"cheese.95", {3.48525, 3.48624, 0.01}},      {"mini-hall2", {2.71415, 2.71502, 0.01}},
    {"network", {293.185, 293.873, 10}},          {"RockSample_4_4", {17.9245, 17.9245, 0.38}},
    {"tiger-grid", {2.12475, 2.54439, 10}},       {"hallway", {0.974196, 1.21916, 10}},
    {"hallway2", {0.283939, 0.925603, 10}},       {"TagAvoid", {-6.32662, -1.43017, 10}},
    {"RockSample_5_7", {23.8774, 27.9233, 10}}};
const std::vector<std::string> kFiles = {
    "tiger.95.POMDP", "paint.95.POMDP", "stand-tiger.95.POMDP", "parr95.95.POMDP", "shuttle.95.POMDP",
    "4x3.95.POMDP",   "cheese.95.POMDP", "mini-hall2.POMDP",    "network.POMDP",   "RockSample_4_4.pomdp",
    "tiger-grid.POMDP", "hallway.POMDP", "hallway2.POMDP",      "TagAvoid.pomdp",  "RockSample_5_7.pomdp"};

std::string stem(const std::string& file) {
  const size_t dot = file.rfind('.');
  std::string s = file.substr(0, dot);
  const size_t slash = s.rfind('/');
  return slash == std::string::npos ? s : s.substr(slash + 1);
}
}  // namespace

int main(int argc, char** argv) {
  double budget = 10, precision = 1e-3;
  bool trace = false;
  sarsop::SarsopOptions options;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--time" && i + 1 < argc) budget = std::atof(argv[++i]);
    else if (arg == "--threads" && i + 1 < argc) parallel::setThreads(std::atoi(argv[++i]));
    else if (arg == "--precision" && i + 1 < argc) precision = std::atof(argv[++i]);
    else if (arg == "--trace") trace = true;
    else if (arg == "--set" && i + 1 < argc) {
      const std::string kv = argv[++i];
      const size_t eq = kv.find('=');
      const std::string k = kv.substr(0, eq);
      const double v = std::atof(kv.substr(eq + 1).c_str());
      if (k == "kappa") options.kappa = v;
      else if (k == "delta") options.delta = v;
      else if (k == "prune_growth") options.pruneGrowth = v;
      else if (k == "sds_bins") options.sdsBins = static_cast<int>(v);
      else if (k == "parallel") options.parallel = v != 0;
      else { std::fprintf(stderr, "unknown option %s\n", k.c_str()); return 2; }
    } else files.push_back(arg);
  }
  if (files.empty())
    for (const auto& f : kFiles) files.push_back(sarsop::testmodels::sharedProblem(f));

  std::printf("%-16s %5s %3s %3s | %8s %-10s %11s %11s %6s %7s %8s | %11s %11s %7s\n", "problem", "S", "A", "O",
              "seconds", "status", "LB", "UB", "|G|", "trials", "beliefs", "ref LB", "ref UB", "ref s");
  for (const auto& file : files) {
    try {
      const pomdp::Model model = file == "tiger-code"  ? sarsop::testmodels::tiger()
                                 : file == "ir-room"   ? sarsop::testmodels::irRoom()
                                 : file == "ir-room2"  ? sarsop::testmodels::irRoom(2, 0.9)
                                 : file == "ir-flat2"  ? pomdp::flattenInformationRewards(sarsop::testmodels::irRoom(2, 0.9))
                                                       : pomdp::readPomdpFile(file);
      sarsop::SarsopEngine engine(model, options);
      pomdp::Termination term;
      term.timeLimitSeconds = budget;
      term.precision = precision;
      Solver::ProgressCallback cb;
      if (trace)
        cb = [](const SolveProgress& p) {
          std::fprintf(stderr, "  %8.2fs  LB %.6g  UB %.6g  |G| %zu  beliefs %zu\n", p.seconds, p.lowerBound,
                       p.upperBound.value_or(0), p.alphaVectors, p.beliefs);
        };
      const SolveResult r = engine.solve(model.initialBelief, term, cb);
      const std::string name = stem(file);
      const auto ref = kReference.find(name);
      std::printf("%-16s %5d %3d %3d | %8.3f %-10s %11.6g %11.6g %6zu %7lld %8zu | ", name.c_str(), model.numStates(),
                  model.numActions(), model.numObservations(), r.seconds, pomdp::toString(r.status).c_str(),
                  r.lowerBound, r.upperBound.value_or(0), r.policy.size(), static_cast<long long>(r.iterations),
                  engine.tree().size());
      if (ref != kReference.end())
        std::printf("%11.6g %11.6g %7.2f\n", ref->second.lower, ref->second.upper, ref->second.seconds);
      else
        std::printf("\n");
      if (trace) std::printf("  %s\n", r.message.c_str());
      std::fflush(stdout);
    } catch (const std::exception& e) {
      std::printf("%-16s error: %s\n", stem(file).c_str(), e.what());
    }
  }
  return 0;
}
