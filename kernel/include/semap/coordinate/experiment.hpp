#pragma once
/// @file The paper's experiments end to end: a world file in; partitions,
/// compiled POMDP-IRs, policies solved in parallel, a coordinated run against
/// the simulated house; traces, a manifest, plots and a summary out. Also the
/// robustness sweep over the true sensor's error factor E.

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "semap/coordinate/coordinator.hpp"
#include "semap/coordinate/trace.hpp"
#include "semap/plugin/config.hpp"

namespace semap::coordinate {

/// What a run is asked to do beyond the run configuration.
struct ExperimentOptions {
  RunConfig config = RunConfig::fromOverrides({});  ///< plugins, [solver] termination, [run] keys
  std::string scenario;                    ///< scenario name; empty = the file's first
  std::optional<double> errorFactor;       ///< override the scenario's E
  std::optional<int> episodeBudget;        ///< override [run] max_partition_steps
  GlobalUpdate update = GlobalUpdate::Program;
  uint64_t seed = 1;                       ///< root seed (solvers, simulator)
  std::string outDir;                      ///< empty: [run] out, else runs/<world>-<scenario>-s<seed>
  std::string resume;                      ///< a checkpoint to resume from
  bool overwrite = false;                  ///< write into an output folder that already holds a run
  std::string policies;                    ///< a policies.json whose policies are reused where identities match
  int stopAfter = 0;                       ///< > 0: stop (checkpointed) after this many steps, as if interrupted
  /// Write policies.json (every alpha vector: tens of MB for the apartment).
  /// It is written anyway whenever a checkpoint may be (checkpoint_every,
  /// stopAfter, resume), since a resumed run needs the same policies.
  bool savePolicies = false;
  bool plots = true;
  bool quiet = false;                      ///< no summary on stdout
  /// Applied to the loaded world before it is compiled (the sensitivity sweep's parameter).
  std::function<void(world::WorldModel&)> adjustWorld;
  /// A run in the simulated house needs a scenario (the true house); a run
  /// against a real robot (`semap online`) does not.
  bool requireScenario = true;
  /// runExperiment: called once, after the solves, as the loop starts (the
  /// CLI installs its SIGINT/SIGTERM handler there: a signal during the
  /// solves still ends semap at once, with nothing of the run to keep).
  std::function<void()> beforeLoop;
  /// runExperiment: asked after every macro step; true ends the run there as
  /// stopAfter does (traces, summary, manifest `interrupted`, a checkpoint
  /// and the policies to resume from), so a Ctrl-C loses nothing.
  std::function<bool()> stopRequested;
};

/// How one partition's policy was obtained.
struct SolveInfo {
  std::string partition;
  size_t states = 0;
  size_t actions = 0;
  size_t observations = 0;
  size_t alphaVectors = 0;
  double seconds = 0;
  double lowerBound = 0;
  std::optional<double> upperBound;
  std::string status;        ///< how this run got it: the solve's status, or "cached"
  bool cached = false;       ///< loaded from policies.json instead of solved (bounds, seconds: the original solve's)
  std::string solvedStatus;  ///< for a cached policy, the original solve's status (empty for files before 2026-12-22)
};

/// A world loaded, partitioned, compiled and solved: everything runs share.
struct PreparedWorld {
  world::WorldModel world;
  std::vector<PartitionPolicy> partitions;
  std::vector<SolveInfo> solves;
  /// The global belief at step 0 (compile::Compiler::initialBelief): the
  /// priors conditioned on the knowledge's evidence.
  compile::GlobalBelief initialBelief;
  std::vector<std::string> inputHashes;  ///< "file: fnv1a" for every file read
  std::string partitioner;               ///< the plugin that made the partitions, or "explicit" (the world's own)
  /// The parameters given to that plugin (the run configuration's, or the
  /// world's `partitions by NAME with ...`), as text; empty for "explicit".
  std::map<std::string, std::string> partitionerParameters;
};

/// A solved policy kept for reuse, with how it was solved where known
/// (policies.json files before 2026-12-22 do not say: NaN bounds, no status).
struct CachedPolicy {
  pomdp::Policy policy;
  double lowerBound = std::numeric_limits<double>::quiet_NaN();
  std::optional<double> upperBound;
  std::string status;
  double seconds = 0;
};

/// Policies by identity: a fingerprint of the partition's model, the solver,
/// its parameters and its seed, so a hit is the policy a solve would give.
using PolicyCache = std::map<std::string, CachedPolicy>;

/// The policies of a policies.json (empty for an empty path or a missing
/// file; a file that cannot be read is warned about and gives none).
PolicyCache loadPolicyCache(const std::string& path);

/// Adds the policies `prepared` holds (solved or reused) to `cache`.
void addPolicies(PolicyCache& cache, const PreparedWorld& prepared);

/// Loads `worldPath` (InputError with every diagnostic on bad input),
/// partitions it, compiles every partition and solves them in parallel with
/// the configured solver; policies of `cache` with the same identity are
/// reused instead of solved. `source` names the cache in the log; with
/// `warnIfNoneFits`, a cache none of whose policies fits is warned about
/// before the solves.
PreparedWorld prepareWorld(const std::string& worldPath, const ExperimentOptions& options, const PolicyCache& cache,
                           const std::string& source, bool warnIfNoneFits);
/// The same with the policies of a policies.json (none for an empty path).
PreparedWorld prepareWorld(const std::string& worldPath, const ExperimentOptions& options,
                           const std::string& policyCache = {});

/// The loop's settings for `world` under `options`: the objective, the
/// episode budget (--budget, else run.max_partition_steps), the run length
/// (run.steps, else the scenario's; 0 without either), the decay, the update.
CoordinatorSettings coordinatorSettings(const world::WorldModel& world, const ExperimentOptions& options);

/// The global update of a run on `world`: Compiler::posterior with the
/// configured inference backend, seeded with `seed`; empty for
/// GlobalUpdate::Lift. The compiler it calls is kept in `keep`.
PosteriorFunction makePosterior(const world::WorldModel& world, const ExperimentOptions& options, uint64_t seed,
                                std::unique_ptr<compile::Compiler>& keep);

/// Writes the policies with their identities (for resume and reuse), and
/// with how each was solved where `solves` says (bounds, status, seconds: a
/// run that reuses them reports the same).
void savePolicies(const std::string& path, const std::vector<PartitionPolicy>& partitions,
                  const std::vector<SolveInfo>& solves);
void savePolicies(const std::string& path, const std::vector<PartitionPolicy>& partitions);
void savePolicies(const std::string& path, const PreparedWorld& prepared);

/// Creates the output folder `out`; refuses (InputError) one that already
/// holds a run (a manifest.json, a checkpoint.json or an online run's
/// transcript.jsonl: a run killed before its manifest) unless `overwrite`.
void createRunFolder(const std::string& out, bool overwrite);

/// What every manifest.json records: semap's version, the world and its
/// inputs' hashes, the scenario and E, the seed, the effective run
/// configuration, the update, the plugins and every partition's solve.
nlohmann::json manifestBase(const PreparedWorld& prepared, const ExperimentOptions& options,
                            const std::string& worldPath);

/// What one run produced.
struct ExperimentResult {
  std::string outDir;
  Trace trace;
  TraceSummary summary;
  bool plotted = false;
  bool interrupted = false;  ///< stopped before its end (stopAfter, stopRequested), with a checkpoint
};

/// One coordinated run of `prepared` (its scenario, E overridden when given),
/// no files written; `seedIndex` picks the simulator's stream.
Trace simulate(const PreparedWorld& prepared, const ExperimentOptions& options, uint64_t seedIndex = 0);

/// The whole experiment: prepare, run (resuming if asked), write steps.csv,
/// decisions.csv, manifest.json, summary.txt, plots; print the summary.
ExperimentResult runExperiment(const std::string& worldPath, const ExperimentOptions& options);

/// One point of the robustness sweep.
struct SweepPoint {
  double errorFactor = 1;
  std::vector<double> meanHellinger;  ///< per seed
  double mean = 0;
  double standardDeviation = 0;
};

/// Runs every (E, seed) pair in parallel with the policies solved once (the
/// modelled sensor does not change with E), writes sweep.csv,
/// sweep_summary.csv, sweep_curves.dat, plots (Fig. 4e/4f) and a manifest
/// into the output folder, and prints a table.
std::vector<SweepPoint> runSweep(const std::string& worldPath, const ExperimentOptions& options,
                                 const std::vector<double>& errorFactors, int seeds);

/// The parameters the sensitivity sweep can vary: decay (lambda, per step),
/// false_positive, detection (the sensor's maximum), commit_reward (R_c),
/// move_cost (per metre), budget (steps per episode).
const std::vector<std::string>& sensitivityParameters();

/// For each value of `parameter`: compile and solve again, run `seeds` seeds,
/// and record the mean Hellinger distance. A partition is not solved again
/// when its policy is known: from `options.policies` (a run's policies.json
/// serves the world's own value), or from an earlier value whose partition
/// had the same model (every value of `decay`, which is the coordinator's,
/// and of `budget`).
/// Writes sensitivity.csv, sensitivity_summary.csv, a plot and a manifest;
/// prints a table. Throws InputError on an unknown parameter.
std::vector<SweepPoint> runSensitivity(const std::string& worldPath, const ExperimentOptions& options,
                                       const std::string& parameter, const std::vector<double>& values, int seeds);

}  // namespace semap::coordinate
