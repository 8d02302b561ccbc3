// sarsop_bench: runs the SARSOP engine on the shared .pomdp problems under one
// time budget and prints a table beside the reference SARSOP's 10 s bounds
// (../shared/benchmarks/pomdp/VALUES.md). Not a test: no assertions.
//   sarsop_bench [--time S] [--threads N] [--precision P] [--trace] [--set k=v] [problem ...]
//   sarsop_bench --kernels   the bound evaluations alone against plain scans, in one run (ratios)

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "sarsop_engine.hpp"
#include "sarsop_models.hpp"
#include "semap/core/parallel.hpp"
#include "semap/pomdp/io.hpp"
#include "upper_bound.hpp"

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
// ---- --kernels: the bound evaluations against plain scans ---------------------
//
// The shapes are the apartment kitchen's after 5 000 trials (54 states, the
// robot's place known, so a support of 27; about 20 000 vectors and 20 000
// sawtooth points), where the two evaluations were 93 % of a solve. The
// baselines are the straightforward scans the engine used before 2026-12-25:
// for Gamma a row-by-row pass per belief over an accumulator; for the
// sawtooth one division per state in state order with an early exit. Both
// sides must give the same values to the bit (checked).

double secondsOf(const std::function<void()>& f, int& reps) {
  using Clock = std::chrono::steady_clock;
  reps = 0;
  const auto start = Clock::now();
  double elapsed = 0;
  do {
    f();
    ++reps;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < 0.5);
  return elapsed / reps;
}

sarsop::SparseBelief kernelBelief(std::mt19937_64& rng, int block, int blockSize) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  pomdp::Vector v = pomdp::Vector::Zero(2 * blockSize);
  for (int s = 0; s < blockSize; ++s) v[block * blockSize + s] = std::pow(10.0, -6.0 * u(rng));
  return sarsop::SparseBelief(v / v.sum());
}

int runKernels() {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(5.0, 2.0);
  const int half = 27, S = 2 * half;
  const size_t vectors = 20000, points = 20000, batch = 32;
  sarsop::LowerBound lb(S);
  pomdp::Vector alpha(S);
  for (size_t j = 0; j < vectors; ++j) {
    for (int s = 0; s < S; ++s) alpha[s] = gauss(rng);
    lb.add(alpha, 0, {}, -1);
  }
  std::vector<sarsop::SparseBelief> beliefs;
  for (size_t i = 0; i < batch; ++i) beliefs.push_back(kernelBelief(rng, 0, half));

  // Gamma: plain row-by-row pass, one belief at a time
  std::vector<double> acc(vectors);
  std::vector<double> plainValue(batch);
  auto plainLower = [&] {
    for (size_t i = 0; i < batch; ++i) {
      const sarsop::SparseBelief& b = beliefs[i];
      std::fill(acc.begin(), acc.end(), 0.0);
      size_t k = 0;
      for (; k + 4 <= b.size(); k += 4) {
        const double *r0 = lb.row(b.index[k]), *r1 = lb.row(b.index[k + 1]), *r2 = lb.row(b.index[k + 2]),
                     *r3 = lb.row(b.index[k + 3]);
        for (size_t j = 0; j < vectors; ++j)
          acc[j] += b.mass[k] * r0[j] + b.mass[k + 1] * r1[j] + b.mass[k + 2] * r2[j] + b.mass[k + 3] * r3[j];
      }
      for (; k < b.size(); ++k) {
        const double* r = lb.row(b.index[k]);
        for (size_t j = 0; j < vectors; ++j) acc[j] += b.mass[k] * r[j];
      }
      double best = -std::numeric_limits<double>::infinity();
      for (size_t j = 0; j < vectors; ++j) best = std::max(best, acc[j]);
      plainValue[i] = best;
    }
  };
  std::vector<sarsop::LowerCache> caches(batch);
  auto singleLower = [&] {
    for (size_t i = 0; i < batch; ++i) {
      caches[i] = sarsop::LowerCache{};
      lb.evaluate(beliefs[i], caches[i]);
    }
  };
  std::vector<const sarsop::SparseBelief*> bp;
  std::vector<sarsop::LowerCache*> cp;
  for (size_t i = 0; i < batch; ++i) {
    bp.push_back(&beliefs[i]);
    cp.push_back(&caches[i]);
  }
  auto batchedLower = [&] {
    for (auto& c : caches) c = sarsop::LowerCache{};
    lb.evaluate(bp.data(), cp.data(), batch);
  };

  // sawtooth: points over both halves of the state space (the robot at one
  // place or the other), probes in one half
  pomdp::Vector corners(S);
  for (int s = 0; s < S; ++s) corners[s] = 12 + gauss(rng);
  sarsop::UpperBound ub(corners);
  struct PlainPoint {
    sarsop::SparseBelief belief;
    double excess;
  };
  std::vector<std::vector<PlainPoint>> byFirst(static_cast<size_t>(S));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (size_t i = 0; i < points; ++i) {
    const sarsop::SparseBelief b = kernelBelief(rng, static_cast<int>(i % 2), half);
    const double value = b.dot(corners) - (0.05 + 3 * u(rng));
    if (ub.add(b, value) < 0) continue;
    byFirst[static_cast<size_t>(b.index.front())].push_back(PlainPoint{b, value - b.dot(corners)});
  }
  std::vector<sarsop::SparseBelief> probes;
  for (size_t i = 0; i < batch; ++i) probes.push_back(kernelBelief(rng, 0, half));
  std::vector<double> plainUpper(batch), fastUpper(batch);
  std::vector<double> dense(static_cast<size_t>(S), 0.0);
  auto plainSawtooth = [&] {
    for (size_t t = 0; t < batch; ++t) {
      const sarsop::SparseBelief& b = probes[t];
      const double corner = b.dot(corners);
      for (size_t k = 0; k < b.size(); ++k) dense[static_cast<size_t>(b.index[k])] = b.mass[k];
      double best = corner;
      for (const int s : b.index)
        for (const PlainPoint& p : byFirst[static_cast<size_t>(s)]) {
          const double need = (best - corner) / p.excess;
          if (need >= 1.0) continue;
          double phi = 1.0;
          for (size_t k = 0; k < p.belief.size() && phi > need; ++k)
            phi = std::min(phi, dense[static_cast<size_t>(p.belief.index[k])] / p.belief.mass[k]);
          if (phi > need) best = corner + phi * p.excess;
        }
      for (size_t k = 0; k < b.size(); ++k) dense[static_cast<size_t>(b.index[k])] = 0.0;
      plainUpper[t] = best;
    }
  };
  auto engineSawtooth = [&] {
    for (size_t t = 0; t < batch; ++t) {
      sarsop::UpperCache cache;
      fastUpper[t] = ub.evaluate(probes[t], cache);
    }
  };

  int reps = 0;
  std::printf("SARSOP's bound evaluations: %d states, supports of %d, %zu vectors, %zu points, %zu beliefs a call\n\n",
              S, half, vectors, ub.size(), batch);
  std::printf("%-34s %12s %8s %10s\n", "evaluation", "us a belief", "reps", "speed-up");
  const double tPlainLower = secondsOf(plainLower, reps);
  std::printf("%-34s %12.1f %8d %10s\n", "Gamma: plain row pass (baseline)", 1e6 * tPlainLower / batch, reps, "1.00x");
  const double tSingle = secondsOf(singleLower, reps);
  bool same = true;
  for (size_t i = 0; i < batch; ++i) same = same && caches[i].value == plainValue[i];
  std::printf("%-34s %12.1f %8d %9.2fx\n", "Gamma: SIMD tiles, one by one", 1e6 * tSingle / batch, reps,
              tPlainLower / tSingle);
  const double tBatched = secondsOf(batchedLower, reps);
  for (size_t i = 0; i < batch; ++i) same = same && caches[i].value == plainValue[i];
  std::printf("%-34s %12.1f %8d %9.2fx\n", "Gamma: SIMD tiles, batch of 32", 1e6 * tBatched / batch, reps,
              tPlainLower / tBatched);
  const double tPlainUpper = secondsOf(plainSawtooth, reps);
  std::printf("%-34s %12.1f %8d %10s\n", "sawtooth: division scan (baseline)", 1e6 * tPlainUpper / batch, reps,
              "1.00x");
  const double tUpper = secondsOf(engineSawtooth, reps);
  for (size_t t = 0; t < batch; ++t) same = same && fastUpper[t] == plainUpper[t];
  std::printf("%-34s %12.1f %8d %9.2fx\n", "sawtooth: multiplication test", 1e6 * tUpper / batch, reps,
              tPlainUpper / tUpper);
  std::printf("\nsame values to the bit: %s\n", same ? "yes" : "NO");
  return same ? 0 : 1;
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
    else if (arg == "--kernels")
      return runKernels();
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
