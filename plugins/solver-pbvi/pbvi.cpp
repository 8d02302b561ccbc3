// PBVI: B = {b0}; alternate sweeps of point-based backups over B with an
// expansion that adds, for each belief, its simulated successor farthest (L1)
// from B (or, with expansion = random, one random action's), so |B| at most
// doubles. Sweeps and expansions run in parallel over
// the beliefs with per-belief random streams, so --threads 1 gives the same
// result.

#include "pbvi.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "semap/core/seeder.hpp"
#include "semap/pomdp/backup.hpp"

namespace semap::solvers {

using pomdp::AlphaMatrix;
using pomdp::AlphaVector;
using pomdp::SparseBelief;

PluginInfo PbviSolver::info() const {
  return {"pbvi", Category::Solver, "1.0",
          "PBVI (Pineau, Gordon & Thrun 2003): point-based value iteration with belief expansion, factored IR backups"};
}

Capabilities PbviSolver::capabilities() const {
  Capabilities c;
  c.anytime = true;
  c.upperBound = false;
  c.informationRewards = true;
  c.parallel = true;
  c.deterministic = true;
  return c;
}

std::vector<ParamSpec> PbviSolver::parameters() const {
  return {
      ParamSpec::integer("max_beliefs", 3000, 1.0, 1e7, "the belief set stops growing at this size"),
      ParamSpec::integer(
          "backups", 10, 1.0, 1e6,
          "backup sweeps over B between two expansions (fewer if a sweep changes no value by more than the precision)"),
      ParamSpec::integer("expansions", 0, 0.0, 1e6, "maximum number of expansions (0 = until max_beliefs)"),
      ParamSpec::integer(
          "policy_beliefs", 4, 0.0, 1e4,
          "greedy-policy trajectories per expansion whose beliefs join B (0 = the paper's expansion only)"),
      ParamSpec::integer("trajectory_backups", 4, 0.0, 1e4,
                         "greedy-policy runs from b0 after every sweep whose beliefs are backed up from the last back "
                         "to b0 (0 = off)"),
      ParamSpec::integer("trajectory_join", 10, 0.0, 1e6,
                         "at most this many beliefs of those runs join B after every sweep (0 = none)"),
      ParamSpec::boolean("past_waits", true,
                         "in a model with IR factors, where the policy waits without committing (its action leaves "
                         "the belief as it is), the trajectory_backups runs go on with another action: the best by "
                         "one step of lookahead or a random one (false = they wait)"),
      ParamSpec::boolean("prune", true,
                         "after every sweep drop the vectors not best at any belief of B (values on B unchanged)"),
      ParamSpec::choice("initial", "blind", {"blind", "min-reward"},
                        "initial value function: the blind-policy vectors, or one vector min R/(1-gamma)"),
      ParamSpec::choice("expansion", "exploratory", {"exploratory", "random"},
                        "successor each belief adds: of one simulated successor per action, the farthest from B "
                        "(the paper's exploratory action), or that of one action drawn at random (Pineau et al. "
                        "2006's SSRA)"),
  };
}

namespace {

constexpr double kSameBelief = 1e-9;  // L1 distance under which two beliefs are one
constexpr size_t kChunk = 256;        // beliefs per parallel backup call (interrupt granularity)
constexpr int kMaxFailedExpansions = 8;  // fruitless expansions in a row before B is final
constexpr double kRoundingTolerance = 1e-13;  // relative change that is rounding, not progress

ParamSet effectiveParams(const std::vector<ParamSpec>& specs, const ParamSet& set) {
  ParamSet p(specs);
  for (const auto& [name, value] : set.values()) p.set(name, value);
  return p;
}

// min_j L1(candidate, B[j]) for j < count, stopping early once it is below `floor`.
double distanceToSet(const SparseBelief& candidate, const std::vector<SparseBelief>& B, size_t count, double floor) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < count; ++j) {
    best = std::min(best, pomdp::l1Distance(candidate, B[j]));
    if (best <= floor) break;
  }
  return best;
}

}  // namespace

SolveResult PbviSolver::solve(const pomdp::Model& model, const pomdp::Vector& initialBelief,
                              const pomdp::Termination& termination, uint64_t seed, const ProgressCallback& progress) {
  const ParamSet p = effectiveParams(parameters(), params_);
  pomdp::TerminationWatch watch(termination);
  SolveResult result;
  // on a model of millions of states the tables alone may outlast the limit
  const auto tables = pomdp::buildBackupContext(model, watch);
  if (!tables)
    return stoppedDuringSetUp(model, initialBelief, watch.interruption(), watch.seconds(),
                              "building the backup tables");
  const pomdp::BackupContext& ctx = *tables;
  const int S = ctx.numStates();
  if (initialBelief.size() != S)
    throw ModelError("pbvi: the initial belief has " + std::to_string(initialBelief.size()) + " entries, the model " +
                     std::to_string(S) + " states");
  const Seeder seeder(seed);
  const size_t maxBeliefs = static_cast<size_t>(p.getInt("max_beliefs"));
  const int64_t backupsPerExpansion = p.getInt("backups");
  const int64_t maxExpansions = p.getInt("expansions");

  const SparseBelief b0(initialBelief);
  pomdp::BeliefSet beliefSet;
  beliefSet.insert(b0);
  const std::vector<SparseBelief>& B = beliefSet.beliefs();
  const int policyTrajectories = static_cast<int>(p.getInt("policy_beliefs"));
  const int backedUpTrajectories = static_cast<int>(p.getInt("trajectory_backups"));
  const size_t joinTrajectories = static_cast<size_t>(p.getInt("trajectory_join"));
  const bool prune = p.getBool("prune");
  const bool pastWaits = p.getBool("past_waits");
  const bool randomExpansion = p.getString("expansion") == "random";
  const int policyDepth = std::clamp(static_cast<int>(std::ceil(2.0 / (1.0 - ctx.discount()))), 10, 200);
  std::vector<AlphaVector> gamma;
  if (p.getString("initial") == "blind")
    gamma = pomdp::blindPolicyVectors(ctx, 1e-8, 100000, [&] { return watch.interrupted(); });
  else
    gamma.push_back(pomdp::minRewardVector(ctx));
  pomdp::removeDuplicateVectors(gamma);
  AlphaMatrix gm(gamma);
  std::vector<double> values = pomdp::valuesAt(gm, B);

  int64_t sweeps = 0, expansions = 0;
  auto report = [&]() {
    if (!progress) return;
    SolveProgress pr;
    pr.seconds = watch.seconds();
    pr.iteration = sweeps;
    pr.lowerBound = values[0];
    pr.alphaVectors = gamma.size();
    pr.beliefs = B.size();
    progress(pr);
  };
  report();

  bool canGrow = true;
  int failedExpansions = 0;
  bool stop = false;
  result.status = pomdp::SolveStatus::IterationLimit;
  std::vector<AlphaVector> next;
  std::vector<double> nextValues;
  while (!stop) {
    // ---- backup sweeps over B
    bool convergedOnB = false;
    for (int64_t k = 0; k < backupsPerExpansion; ++k) {
      if (auto why = watch.reason(sweeps)) {
        result.status = *why;
        stop = true;
        break;
      }
      next.assign(B.size(), AlphaVector{});
      nextValues.assign(B.size(), 0.0);
      size_t done = 0;
      for (; done < B.size(); done += kChunk) {
        if (watch.interrupted()) break;
        const size_t end = std::min(B.size(), done + kChunk);
        parallel::forEach(done, end, [&](size_t i) {
          double v = 0;
          next[i] = pomdp::backup(ctx, gm, B[i], &v);
          nextValues[i] = v;
        });
      }
      if (done < B.size()) {
        // interrupted mid-sweep: keep the old vectors with the new ones so far
        for (size_t i = 0; i < std::min(done, B.size()); ++i) gamma.push_back(std::move(next[i]));
        pomdp::removeDuplicateVectors(gamma);
        gm.assign(gamma);
        values = pomdp::valuesAt(gm, B);
        result.status = watch.reason(sweeps).value_or(pomdp::SolveStatus::TimeLimit);
        stop = true;
        break;
      }
      // never lower a belief's value: where the backup is worse, keep the old best vector
      std::vector<char> oldKept(gamma.size(), 0);
      for (size_t i = 0; i < B.size(); ++i)
        if (nextValues[i] < values[i]) {
          const size_t old = gm.argmax(B[i]);
          if (!oldKept[old]) {
            oldKept[old] = 1;
            next.push_back(gamma[old]);
          }
        }
      ++sweeps;
      pomdp::removeDuplicateVectors(next);
      gamma.swap(next);
      gm.assign(gamma);
      if (prune) {
        // keep only the vectors best at some belief of B: B's values stay
        std::vector<size_t> best(B.size());
        parallel::forEach(0, B.size(), [&](size_t i) { best[i] = gm.argmax(B[i]); });
        std::vector<char> used(gamma.size(), 0);
        for (size_t j : best) used[j] = 1;
        size_t out = 0;
        for (size_t j = 0; j < gamma.size(); ++j)
          if (used[j]) {
            if (out != j) gamma[out] = std::move(gamma[j]);
            ++out;
          }
        if (out < gamma.size()) {
          gamma.resize(out);
          gm.assign(gamma);
        }
      }
      nextValues = pomdp::valuesAt(gm, B);
      // b0's ancestors: greedy runs from b0 backed up from their ends back to
      // b0, so that value found deep along the policy reaches b0 in one pass
      if (backedUpTrajectories > 0) {
        Rng rng = seeder.stream("pbvi.trajectories", static_cast<uint64_t>(sweeps));
        std::vector<SparseBelief> visited;
        const size_t before = B.size();
        if (pomdp::backUpGreedyTrajectories(ctx, gamma, gm, b0, {backedUpTrajectories, policyDepth, pastWaits}, rng,
                                            joinTrajectories > 0 ? &visited : nullptr,
                                            [&] { return watch.interrupted(); }) > 0)
          nextValues = pomdp::valuesAt(gm, B);
        for (size_t v = 0; v < visited.size() && B.size() < maxBeliefs && B.size() - before < joinTrajectories; ++v)
          beliefSet.insert(visited[v]);
        if (B.size() > before) {
          const std::vector<SparseBelief> grown(B.begin() + static_cast<std::ptrdiff_t>(before), B.end());
          const std::vector<double> grownValues = pomdp::valuesAt(gm, grown);
          nextValues.insert(nextValues.end(), grownValues.begin(), grownValues.end());
        }
      }
      double change = 0, largest = 0;
      for (size_t i = 0; i < values.size(); ++i) {
        change = std::max(change, std::abs(nextValues[i] - values[i]));
        largest = std::max(largest, std::abs(nextValues[i]));
      }
      values.swap(nextValues);
      report();
      // the precision, or what rounding leaves on these values (a few hundred
      // ulps); <=, so that a precision of 0 is met by an exact fixed point
      // (until 2026-12-25 `change < 0` never held, audit P)
      if (change <= std::max(termination.precision, kRoundingTolerance * largest)) {
        convergedOnB = true;
        break;
      }
    }
    if (stop) break;
    if (maxExpansions > 0 && expansions >= maxExpansions) canGrow = false;
    if (B.size() >= maxBeliefs) canGrow = false;
    if (!canGrow) {
      if (convergedOnB) {
        result.status = pomdp::SolveStatus::Converged;
        break;
      }
      continue;
    }

    // ---- expansion: per belief, the simulated successor farthest from B
    const size_t m = B.size();
    std::vector<SparseBelief> candidate(m);
    std::vector<double> distance(m, 0.0);
    const std::string streamName = "pbvi.expand." + std::to_string(expansions);
    bool interrupted = false;
    for (size_t done = 0; done < m && !interrupted; done += kChunk) {
      if (watch.interrupted()) {
        interrupted = true;
        break;
      }
      parallel::forEach(done, std::min(m, done + kChunk), [&](size_t i) {
        Rng rng = seeder.stream(streamName, i);
        SparseBelief successor;
        double best = kSameBelief;
        // one simulated successor per action, the farthest kept (the paper's), or one random action's
        int first = 0, last = ctx.numActions();
        if (randomExpansion) {
          first = std::uniform_int_distribution<int>(0, ctx.numActions() - 1)(rng);
          last = first + 1;
        }
        for (int a = first; a < last; ++a) {
          const int s = pomdp::sampleState(B[i], rng);
          const int s2 = pomdp::sampleNextState(ctx, s, a, rng);
          const int o = pomdp::sampleObservation(ctx, s2, a, rng);
          if (pomdp::updateBelief(ctx, B[i], a, o, successor) <= 0) continue;
          const double d = distanceToSet(successor, B, m, best);
          if (d > best) {
            best = d;
            candidate[i] = successor;
            distance[i] = d;
          }
        }
      });
    }
    if (interrupted) {
      result.status = watch.reason(sweeps).value_or(pomdp::SolveStatus::TimeLimit);
      break;
    }
    size_t added = 0;
    for (size_t i = 0; i < m && B.size() < maxBeliefs; ++i) {
      if (distance[i] <= kSameBelief) continue;
      // not a copy of a belief added earlier in this expansion
      if (beliefSet.insert(candidate[i])) ++added;
    }
    // beliefs the greedy policy meets, so that execution agrees with the bound
    // there; at most as many as the expansion proper added (at least one)
    if (policyTrajectories > 0) {
      Rng policyRng = seeder.stream("pbvi.policy", static_cast<uint64_t>(expansions));
      const size_t quota = std::max<size_t>(added, 1);
      size_t fromPolicy = 0;
      for (const auto& b : pomdp::greedyTrajectoryBeliefs(ctx, gm, gamma, b0,
                                                          {policyTrajectories, policyDepth, pastWaits}, policyRng)) {
        if (B.size() >= maxBeliefs || fromPolicy >= quota) break;
        if (beliefSet.insert(b)) ++fromPolicy;
      }
      added += fromPolicy;
    }
    ++expansions;
    // one sample per action can miss every new belief; give up only after
    // several fruitless expansions in a row (each draws new samples)
    failedExpansions = added == 0 ? failedExpansions + 1 : 0;
    if (failedExpansions >= kMaxFailedExpansions) canGrow = false;
    std::vector<SparseBelief> grown(B.begin() + static_cast<std::ptrdiff_t>(m), B.end());
    const std::vector<double> grownValues = pomdp::valuesAt(gm, grown);
    values.insert(values.end(), grownValues.begin(), grownValues.end());
  }

  result.policy.numStates = S;
  result.policy.vectors = std::move(gamma);
  result.lowerBound = pomdp::valueAt(result.policy.vectors, initialBelief);
  result.seconds = watch.seconds();
  result.iterations = sweeps;
  result.message = std::to_string(B.size()) + " beliefs, " + std::to_string(expansions) + " expansions, " +
                   std::to_string(sweeps) + " sweeps";
  return result;
}

}  // namespace semap::solvers
