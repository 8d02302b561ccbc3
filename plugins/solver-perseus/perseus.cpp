// Perseus: sample B once, then randomized backup stages in which every belief
// of B keeps at least its value, until no belief improves by more than the
// precision. Backups of a batch are computed in parallel; the batch size is a
// parameter (never the thread count), so --threads 1 gives the same result.

#include "perseus.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "semap/core/seeder.hpp"
#include "semap/pomdp/backup.hpp"

namespace semap::solvers {

using pomdp::AlphaMatrix;
using pomdp::AlphaVector;
using pomdp::SparseBelief;

PluginInfo PerseusSolver::info() const {
  return {"perseus", Category::Solver, "1.0",
          "Perseus (Spaan & Vlassis 2005): randomized point-based value iteration with factored IR backups"};
}

Capabilities PerseusSolver::capabilities() const {
  Capabilities c;
  c.anytime = true;
  c.upperBound = false;
  c.informationRewards = true;
  c.parallel = true;
  c.deterministic = true;
  return c;
}

std::vector<ParamSpec> PerseusSolver::parameters() const {
  return {
      ParamSpec::integer(
          "beliefs", 0, 0.0, 1e7,
          "number of beliefs sampled by random exploration (0 = automatic: 50*|S| clamped to [500, 10000], fewer "
          "(down to 500) where their supports would add up to more than 2e6 states)"),
      ParamSpec::integer("depth", 100, 1.0, 1e6,
                         "length of each random-exploration trajectory before it restarts at b0"),
      ParamSpec::choice("initial", "blind", {"blind", "min-reward"},
                        "initial value function: the blind-policy vectors, or one vector min R/(1-gamma) (the paper; "
                        "slow to climb where rewards are spread, e.g. 180 stages on Tag)"),
      ParamSpec::integer("batch", 1, 1.0, 4096.0,
                         "beliefs backed up together per step of a stage (1 = the paper; more backs up in parallel)"),
      ParamSpec::integer("policy_beliefs", 4, 0.0, 1e4,
                         "greedy-policy trajectories per stage whose beliefs join B (0 = the paper's fixed B; B grows "
                         "to at most twice its size)"),
      ParamSpec::integer("trajectory_backups", 4, 0.0, 1e4,
                         "greedy-policy runs from b0 before every stage whose beliefs are backed up from the last back "
                         "to b0, adding only vectors that raise a value (0 = off)"),
      ParamSpec::boolean("past_waits", false,
                         "in a model with IR factors, where the policy waits without committing, those runs go on with "
                         "another action: the best by one step of lookahead or a random one (PBVI's default; here "
                         "off: the random walks of B already explore)"),
      ParamSpec::real("stage_precision", 0.0, 0.0, 1e6,
                      "stop when a stage improves no belief by more than this (0 = use the termination's precision)"),
  };
}

namespace {

constexpr size_t kSweepChunk = 256;  // beliefs per parallel call of a full sweep (interrupt granularity)
constexpr double kRoundingTolerance = 1e-13;  // relative change that is rounding, not progress

ParamSet effectiveParams(const std::vector<ParamSpec>& specs, const ParamSet& set) {
  ParamSet p(specs);
  for (const auto& [name, value] : set.values()) p.set(name, value);
  return p;
}

}  // namespace

SolveResult PerseusSolver::solve(const pomdp::Model& model, const pomdp::Vector& initialBelief,
                                 const pomdp::Termination& termination, uint64_t seed,
                                 const ProgressCallback& progress) {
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
    throw ModelError("perseus: the initial belief has " + std::to_string(initialBelief.size()) + " entries, the model " +
                     std::to_string(S) + " states");
  const SparseBelief b0(initialBelief);
  const Seeder seeder(seed);

  size_t count = static_cast<size_t>(p.getInt("beliefs"));
  const bool automatic = count == 0;
  if (automatic) count = static_cast<size_t>(std::clamp(50 * S, 500, 10000));
  const int depth = static_cast<int>(p.getInt("depth"));
  const size_t batch = static_cast<size_t>(p.getInt("batch"));
  const double stagePrecision =
      p.getReal("stage_precision") > 0 ? p.getReal("stage_precision") : termination.precision;

  Rng exploreRng = seeder.stream("perseus.beliefs");
  pomdp::BeliefSet beliefSet;
  // The automatic size also stops once B's supports add up to kAutomaticSupport
  // states (at 500 beliefs at the least): a stage reads every belief of B for
  // each new vector, so where beliefs span thousands of states 10 000 of them
  // left a handful of stages in the budget and no value (docs/solvers.md,
  // "Rooms larger than the apartment's"). It binds on none of the shared
  // problems, nor on the apartment's rooms.
  constexpr size_t kAutomaticSupport = 2000000, kAutomaticLeast = 500;
  bool supportLimited = false;
  for (const auto& b : pomdp::exploreBeliefs(
           ctx, b0, count, depth, exploreRng, [&] { return watch.interrupted(); },
           automatic ? kAutomaticSupport : std::numeric_limits<size_t>::max(), kAutomaticLeast, &supportLimited))
    beliefSet.insert(b);
  if (supportLimited) count = beliefSet.size();
  const std::vector<SparseBelief>& B = beliefSet.beliefs();
  size_t n = B.size();
  const int policyTrajectories = static_cast<int>(p.getInt("policy_beliefs"));
  const int backedUpTrajectories = static_cast<int>(p.getInt("trajectory_backups"));
  const bool pastWaits = p.getBool("past_waits");
  const int policyDepth = std::clamp(static_cast<int>(std::ceil(2.0 / (1.0 - ctx.discount()))), 10, 200);
  const size_t maxBeliefs = 2 * std::max(count, n);

  std::vector<AlphaVector> V;
  if (p.getString("initial") == "blind")
    V = pomdp::blindPolicyVectors(ctx, 1e-8, 100000, [&] { return watch.interrupted(); });
  else
    V.push_back(pomdp::minRewardVector(ctx));
  AlphaMatrix Vm(V);
  std::vector<double> values = pomdp::valuesAt(Vm, B);

  auto report = [&](int64_t iteration) {
    if (!progress) return;
    SolveProgress pr;
    pr.seconds = watch.seconds();
    pr.iteration = iteration;
    pr.lowerBound = values[0];  // B[0] is b0
    pr.alphaVectors = V.size();
    pr.beliefs = n;
    progress(pr);
  };
  report(0);

  result.status = pomdp::SolveStatus::IterationLimit;
  int64_t stage = 0;
  std::vector<size_t> todo;
  std::vector<double> newValue(n);
  std::vector<AlphaVector> newV;
  std::vector<char> oldUsed;
  bool interrupted = false;
  for (;;) {
    if (auto why = watch.reason(stage)) {
      result.status = *why;
      break;
    }
    // b0's ancestors: greedy runs from b0 backed up from their ends back to
    // b0 before the stage; a vector joins V only where it raises a value, so
    // none decreases, and the stage then builds on them
    double passImprovement = 0;
    if (backedUpTrajectories > 0) {
      Rng rng = seeder.stream("perseus.trajectories", static_cast<uint64_t>(stage));
      if (pomdp::backUpGreedyTrajectories(ctx, V, Vm, b0, {backedUpTrajectories, policyDepth, pastWaits}, rng, nullptr,
                                          [&] { return watch.interrupted(); }) > 0) {
        std::vector<double> raised = pomdp::valuesAt(Vm, B);
        for (size_t i = 0; i < n; ++i) passImprovement = std::max(passImprovement, raised[i] - values[i]);
        values.swap(raised);
      }
    }
    Rng stageRng = seeder.stream("perseus.stage", static_cast<uint64_t>(stage));
    todo.resize(n);
    std::iota(todo.begin(), todo.end(), size_t{0});
    std::fill(newValue.begin(), newValue.end(), -std::numeric_limits<double>::infinity());
    newV.clear();
    oldUsed.assign(V.size(), 0);
    std::vector<size_t> chosen;
    std::vector<SparseBelief> chosenBeliefs;
    while (!todo.empty()) {
      if (watch.interrupted()) {
        interrupted = true;
        break;
      }
      // pick up to `batch` distinct beliefs of B~ at random
      chosen.clear();
      const size_t k = std::min(batch, todo.size());
      for (size_t j = 0; j < k; ++j) {
        std::uniform_int_distribution<size_t> pick(j, todo.size() - 1);
        std::swap(todo[j], todo[pick(stageRng)]);
        chosen.push_back(todo[j]);
      }
      chosenBeliefs.clear();
      for (size_t i : chosen) chosenBeliefs.push_back(B[i]);
      std::vector<double> backedUpValue;
      std::vector<AlphaVector> backedUp = pomdp::backupAll(ctx, Vm, chosenBeliefs, &backedUpValue);
      const size_t firstNew = newV.size();
      for (size_t j = 0; j < k; ++j) {
        const size_t i = chosen[j];
        if (backedUpValue[j] >= values[i]) {
          newV.push_back(std::move(backedUp[j]));
        } else {
          // the backup would lower b's value: keep V_n's best vector at b
          const size_t old = Vm.argmax(B[i]);
          if (!oldUsed[old]) {
            oldUsed[old] = 1;
            newV.push_back(V[old]);
          }
        }
      }
      // the new vectors' values on what is left of B~
      const size_t added = newV.size() - firstNew;
      parallel::forEach(0, todo.size(), [&](size_t t) {
        const size_t i = todo[t];
        double best = newValue[i];
        for (size_t j = firstNew; j < firstNew + added; ++j) best = std::max(best, B[i].dot(newV[j].values));
        newValue[i] = best;
      });
      // a backed-up belief leaves B~ even when rounding puts its new value a
      // hair under the old one (it would otherwise be picked forever)
      for (size_t i : chosen) newValue[i] = std::max(newValue[i], values[i]);
      // B~ keeps the beliefs whose value has not yet reached V_n's
      todo.erase(std::remove_if(todo.begin(), todo.end(), [&](size_t i) { return newValue[i] >= values[i]; }),
                 todo.end());
    }
    if (interrupted) {
      // mid-stage: V_n together with the vectors of V_{n+1} so far is a valid
      // lower bound at least as high as V_n everywhere
      for (auto& alpha : newV) V.push_back(std::move(alpha));
      pomdp::removeDuplicateVectors(V);
      Vm.assign(V);
      values = pomdp::valuesAt(Vm, B);
      result.status = watch.reason(stage).value_or(pomdp::SolveStatus::TimeLimit);
      break;
    }
    ++stage;
    pomdp::removeDuplicateVectors(newV);
    AlphaMatrix newVm(newV);
    std::vector<double> nextValues = pomdp::valuesAt(newVm, B);
    double improvement = passImprovement;
    for (size_t i = 0; i < n; ++i) improvement = std::max(improvement, nextValues[i] - values[i]);
    V.swap(newV);
    Vm = std::move(newVm);
    values.swap(nextValues);
    report(stage);
    // beliefs the greedy policy meets join B, so that execution agrees with the bound there
    if (policyTrajectories > 0 && n < maxBeliefs) {
      Rng policyRng = seeder.stream("perseus.policy", static_cast<uint64_t>(stage));
      const size_t before = n;
      for (const auto& b :
           pomdp::greedyTrajectoryBeliefs(ctx, Vm, V, b0, {policyTrajectories, policyDepth}, policyRng)) {
        if (B.size() >= maxBeliefs) break;
        beliefSet.insert(b);
      }
      n = B.size();
      if (n > before) {
        const std::vector<SparseBelief> added(B.begin() + static_cast<std::ptrdiff_t>(before), B.end());
        const std::vector<double> addedValues = pomdp::valuesAt(Vm, added);
        values.insert(values.end(), addedValues.begin(), addedValues.end());
        newValue.resize(n);
        continue;  // not converged while B grows
      }
    }
    // the stage precision, or what rounding leaves on these values (a few
    // hundred ulps): at 1e13 a backup moves a value by more than 1e-3 from
    // rounding alone, and no stage ever converged (audit P)
    double largest = 0;
    for (double v : values) largest = std::max(largest, std::abs(v));
    const double tolerance = std::max(stagePrecision, kRoundingTolerance * largest);
    if (improvement > tolerance) continue;
    // A stage that improves little may only mean its random backups missed
    // the beliefs where value has yet to propagate (a stage can end after one
    // backup). Converged only if the Bellman residual on all of B is small;
    // otherwise the improving vectors of that full sweep join V.
    std::vector<AlphaVector> sweep(n);
    std::vector<double> sweepValue(n, 0.0);
    size_t done = 0;
    for (; done < n; done += kSweepChunk) {
      if (watch.interrupted()) break;
      parallel::forEach(done, std::min(n, done + kSweepChunk), [&](size_t i) {
        double v = 0;
        sweep[i] = pomdp::backup(ctx, Vm, B[i], &v);
        sweepValue[i] = v;
      });
    }
    double residual = 0;
    size_t joined = 0;
    for (size_t i = 0; i < std::min(done, n); ++i) {
      residual = std::max(residual, sweepValue[i] - values[i]);
      if (sweepValue[i] > values[i] + tolerance) {
        V.push_back(std::move(sweep[i]));
        ++joined;
      }
    }
    if (joined > 0) {
      pomdp::removeDuplicateVectors(V);
      Vm.assign(V);
      values = pomdp::valuesAt(Vm, B);
    }
    if (done < n) {
      result.status = watch.reason(stage).value_or(pomdp::SolveStatus::TimeLimit);
      break;
    }
    if (residual <= tolerance) {  // <=: a precision of 0 is met by an exact fixed point
      result.status = pomdp::SolveStatus::Converged;
      break;
    }
  }

  result.policy.numStates = S;
  result.policy.vectors = std::move(V);
  result.lowerBound = pomdp::valueAt(result.policy.vectors, initialBelief);
  result.seconds = watch.seconds();
  result.iterations = stage;
  result.message = std::to_string(n) + " beliefs, " + std::to_string(stage) + " stages";
  return result;
}

}  // namespace semap::solvers
