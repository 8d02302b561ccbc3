// The experiments end to end (see experiment.hpp).

#include "semap/coordinate/experiment.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <variant>

#include "semap/compile/compiler.hpp"
#include "semap/coordinate/metrics.hpp"
#include "semap/core/error.hpp"
#include "semap/core/files.hpp"
#include "semap/core/log.hpp"
#include "semap/core/memory.hpp"
#include "semap/core/parallel.hpp"
#include "semap/core/seeder.hpp"
#include "semap/core/version.hpp"
#include "semap/dsl/loader.hpp"
#include "semap/sim/simulator.hpp"

namespace semap::coordinate {

namespace fs = std::filesystem;

namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

world::WorldModel loadChecked(const std::string& path, const ExperimentOptions& options) {
  DiagnosticSink sink;
  dsl::LoadOptions load;
  load.scenario = options.scenario;
  load.sensorErrorFactor = options.errorFactor;
  load.partitionsReplaced = options.config.partitionerNamed();
  world::WorldModel w = dsl::loadWorld(path, sink, load);
  if (sink.hasErrors()) throw InputError(sink.renderToString());
  if (!w.scenario && options.requireScenario)
    throw InputError(path + ": the world declares no scenario: `semap run` needs one (the true house to simulate)");
  return w;
}

std::string solverIdentityText(const RunConfig& config, uint64_t solverSeed) {
  std::ostringstream s;
  s << config.solver.name << '|';
  for (const auto& [k, v] : config.solver.values.values()) s << k << '=' << semap::toString(v) << ';';
  s << '|';
  for (const auto& [k, v] : config.solve.values()) {
    // no memory limit (the default) leaves the identities of earlier versions
    if (k == "memory" && std::isinf(config.solve.getReal(k))) continue;
    s << k << '=' << semap::toString(v) << ';';
  }
  s << '|' << solverSeed;
  return s.str();
}

nlohmann::json policyToJson(const PartitionPolicy& p, const SolveInfo* solved) {
  nlohmann::json vectors = nlohmann::json::array();
  for (const auto& a : p.policy.vectors) {
    std::vector<double> values(a.values.data(), a.values.data() + a.values.size());
    vectors.push_back({{"action", a.action}, {"ir", a.irChoices}, {"values", values}});
  }
  nlohmann::json j{{"partition", p.compiled.partition.name},
                   {"identity", p.identity},
                   {"states", p.policy.numStates},
                   {"vectors", vectors}};
  // how it was solved, so that a run reusing it (--policies, --resume) reports the same bounds
  if (solved) {
    j["solve"] = {{"lower_bound", solved->lowerBound},
                  {"status", solved->status},
                  {"seconds", solved->seconds},
                  {"upper_bound", solved->upperBound ? nlohmann::json(*solved->upperBound) : nlohmann::json(nullptr)}};
  }
  return j;
}

}  // namespace

PolicyCache loadPolicyCache(const std::string& path) {
  PolicyCache out;
  if (path.empty() || !fs::exists(path)) return out;
  try {
    std::ifstream in(path);
    nlohmann::json j;
    in >> j;
    for (const auto& p : j.at("policies")) {
      CachedPolicy cached;
      pomdp::Policy& policy = cached.policy;
      policy.numStates = p.at("states").get<int>();
      for (const auto& v : p.at("vectors")) {
        pomdp::AlphaVector a;
        a.action = v.at("action").get<int>();
        a.irChoices = v.at("ir").get<std::vector<int>>();
        const auto values = v.at("values").get<std::vector<double>>();
        a.values = Eigen::Map<const pomdp::Vector>(values.data(), static_cast<Eigen::Index>(values.size()));
        policy.vectors.push_back(std::move(a));
      }
      if (p.contains("solve")) {
        const auto& solve = p.at("solve");
        if (solve.at("lower_bound").is_number()) cached.lowerBound = solve.at("lower_bound").get<double>();
        if (solve.at("upper_bound").is_number()) cached.upperBound = solve.at("upper_bound").get<double>();
        cached.status = solve.at("status").get<std::string>();
        cached.seconds = solve.at("seconds").get<double>();
      }
      out[p.at("identity").get<std::string>()] = std::move(cached);
    }
  } catch (const std::exception& e) {
    log::warn("ignoring the policy cache {}: {}", path, e.what());
    out.clear();
  }
  return out;
}

void addPolicies(PolicyCache& cache, const PreparedWorld& prepared) {
  for (size_t n = 0; n < prepared.partitions.size(); ++n) {
    const PartitionPolicy& p = prepared.partitions[n];
    if (p.identity.empty() || p.policy.empty()) continue;
    CachedPolicy& c = cache[p.identity];
    c.policy = p.policy;
    if (n < prepared.solves.size()) {
      const SolveInfo& info = prepared.solves[n];
      c.lowerBound = info.lowerBound;
      c.upperBound = info.upperBound;
      c.status = info.cached ? info.solvedStatus : info.status;
      c.seconds = info.seconds;
    }
  }
}

namespace {

std::vector<std::string> partitionNames(const PreparedWorld& p) {
  std::vector<std::string> names;
  for (const auto& part : p.partitions) names.push_back(part.compiled.partition.name);
  return names;
}

std::string timestamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

/// Creates the folder --out names (or run.out) before any solve, so that a bad
/// folder is reported at once rather than after minutes of solving.
void createGivenOutputFolder(const ExperimentOptions& options) {
  const std::string out = !options.outDir.empty() ? options.outDir : options.config.run.getString("out");
  if (out.empty()) return;
  // a finished or interrupted run's traces are not written over unasked; a
  // resume continues the run of its checkpoint's own folder
  std::error_code ec;
  const bool resumingHere =
      !options.resume.empty() &&
      fs::weakly_canonical(fs::path(options.resume).parent_path(), ec) == fs::weakly_canonical(fs::path(out), ec);
  if (resumingHere)
    createOutputFolder(out);
  else
    createRunFolder(out, options.overwrite);
}

std::string defaultOut(const ExperimentOptions& options, const world::WorldModel& w, const std::string& kind) {
  if (!options.outDir.empty()) return options.outDir;
  const std::string configured = options.config.run.getString("out");
  if (!configured.empty()) return configured;
  return "runs/" + w.name + "-" + (w.scenario ? w.scenario->name : kind) + "-s" + std::to_string(options.seed) + "-" +
         timestamp();
}

}  // namespace

void createRunFolder(const std::string& out, bool overwrite) {
  // a finished run (manifest.json), or one that was killed before its
  // manifest: its checkpoint, or an online run's transcript, is its record
  if (!overwrite)
    for (const char* record : {"manifest.json", "checkpoint.json", "transcript.jsonl"})
      if (fs::exists(fs::path(out) / record))
        throw InputError(out + ": the folder already holds a run (" + record +
                         "); choose another --out, remove it, or pass --overwrite");
  createOutputFolder(out);
}

nlohmann::json manifestBase(const PreparedWorld& prepared, const ExperimentOptions& options, const std::string& worldPath) {
  nlohmann::json m;
  m["semap_version"] = SEMAP_VERSION_STRING;
  m["world"] = worldPath;
  m["world_name"] = prepared.world.name;
  m["scenario"] = prepared.world.scenario ? prepared.world.scenario->name : "";
  m["error_factor"] = prepared.world.scenario ? prepared.world.scenario->sensorErrorFactor : 1.0;
  m["inputs"] = prepared.inputHashes;
  m["seed"] = options.seed;
  m["config"] = options.config.toToml();
  m["global_update"] = toString(options.update);
  m["plugins"] = {{"solver", options.config.solver.name},
                  {"inference", options.config.inference.name},
                  {"partitioner", prepared.partitioner}};
  // each value as what it is: a whole number, a number, true/false, or text
  // (they are kept as text, from the world file or the configuration)
  nlohmann::json partitionerParameters = nlohmann::json::object();
  for (const auto& [key, text] : prepared.partitionerParameters) {
    nlohmann::json value = text;
    char* end = nullptr;
    errno = 0;
    const long long whole = std::strtoll(text.c_str(), &end, 10);
    if (!text.empty() && *end == '\0' && errno == 0) {
      value = whole;
    } else {
      const double real = std::strtod(text.c_str(), &end);
      if (!text.empty() && *end == '\0' && std::isfinite(real))
        value = real;
      else if (text == "true" || text == "false")
        value = text == "true";
    }
    partitionerParameters[key] = value;
  }
  m["partitioner_parameters"] = partitionerParameters;
  nlohmann::json parts = nlohmann::json::array();
  for (size_t n = 0; n < prepared.partitions.size(); ++n) {
    const auto& s = prepared.solves[n];
    nlohmann::json j = {{"name", s.partition},
                        {"states", s.states},
                        {"actions", s.actions},
                        {"observations", s.observations},
                        {"alpha_vectors", s.alphaVectors},
                        {"solve_seconds", s.seconds},
                        {"lower_bound", s.lowerBound},
                        {"status", s.status},
                        {"cached", s.cached},
                        {"solved_status", s.cached ? s.solvedStatus : s.status},
                        {"identity", prepared.partitions[n].identity}};
    if (s.upperBound) j["upper_bound"] = *s.upperBound;
    parts.push_back(j);
  }
  m["partitions"] = parts;
  return m;
}

namespace {

// Whole or absent: a full disk is an error, and the file it would have
// replaced stays as it was (audit J: a truncated temporary was renamed over it).
void writeJson(const std::string& path, const nlohmann::json& j) {
  writeFileAtomically(path, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
}

std::string summaryText(const PreparedWorld& prepared, const TraceSummary& s, const ExperimentOptions& options) {
  const auto& w = prepared.world;
  std::ostringstream out;
  out << std::fixed << std::setprecision(3);
  out << "world " << w.name << ", scenario " << w.scenario->name << ", E = " << w.scenario->sensorErrorFactor
      << ", seed " << options.seed << ", " << s.steps << " steps, update " << toString(options.update) << "\n";
  out << "mean Hellinger distance " << s.meanHellinger << " (";
  for (size_t i = 0; i < w.objects.size(); ++i)
    out << (i ? ", " : "") << w.objects[i].name << " " << s.meanHellingerPerObject[i];
  out << "); final";
  for (size_t i = 0; i < w.objects.size(); ++i) out << " " << w.objects[i].name << " " << s.finalHellinger[i];
  out << "\n";
  out << "episodes per partition:";
  for (size_t n = 0; n < prepared.partitions.size(); ++n)
    out << " " << prepared.partitions[n].compiled.partition.name << " " << s.episodesPerPartition[n] << " ("
        << s.stepsPerPartition[n] << " steps)";
  out << "\n";
  for (const auto& r : s.recoveries)
    out << "change at step " << r.step << ": " << w.objects[r.object].name << " H " << r.before << " -> peak "
        << r.peak
        << (r.stepsToRecover >= 0 ? ", recovered (H <= 0.5) after " + std::to_string(r.stepsToRecover) + " steps"
                                  : std::string(", not recovered (H > 0.5 until the next change or the end)"))
        << "\n";
  if (!s.liftedUpdates.empty()) {
    out << "global updates by the Eq. 13 lift instead of inference (the backend missed its precision, or no world "
           "explained the camera's answers): "
        << s.liftedUpdates.size() << ", at step";
    for (int step : s.liftedUpdates) out << " " << step;
    out << "\n";
  }
  if (s.cameraLooks > 0)
    out << "camera consistency: z = " << std::setprecision(2) << s.cameraRunZ << " over " << s.cameraLooks
        << " looks (about 0 when the answers are as likely as the sensor model predicts; below 0 less likely)\n"
        << std::setprecision(3);
  if (!s.cameraAlarms.empty()) {
    const auto& first = s.cameraAlarms.front();
    out << "camera: its answers were less likely than the sensor model predicts " << s.cameraAlarms.size()
        << (s.cameraAlarms.size() == 1 ? " time" : " times") << ", first at step " << first.step
        << " (z = " << std::setprecision(1) << first.z << " over " << first.looks << " looks; z = " << s.cameraZ
        << " at the end): the true sensor may be worse than the world's sensor block says\n"
        << std::setprecision(3);
  }
  if (w.objective.kind == world::Objective::Kind::Task) {
    out << "task " << w.objects[w.objective.carried].name << " next to " << w.objects[w.objective.target].name << ": "
        << (s.taskCompleted ? "completed at step " + std::to_string(s.taskCompletedStep) : std::string("NOT completed"));
    out << (s.graspStep >= 0 ? ", grasped at step " + std::to_string(s.graspStep) : std::string(", never grasped"))
        << "\n";
  }
  return out.str();
}

}  // namespace

void savePolicies(const std::string& path, const std::vector<PartitionPolicy>& partitions) {
  savePolicies(path, partitions, {});
}

void savePolicies(const std::string& path, const PreparedWorld& prepared) {
  savePolicies(path, prepared.partitions, prepared.solves);
}

void savePolicies(const std::string& path, const std::vector<PartitionPolicy>& partitions,
                  const std::vector<SolveInfo>& solves) {
  nlohmann::json j;
  j["format"] = "semap-policies";
  nlohmann::json arr = nlohmann::json::array();
  for (size_t n = 0; n < partitions.size(); ++n)
    arr.push_back(policyToJson(partitions[n], n < solves.size() ? &solves[n] : nullptr));
  j["policies"] = arr;
  writeFileAtomically(path, [&](std::ostream& out) { out << j.dump() << "\n"; });
}

PreparedWorld prepareWorld(const std::string& worldPath, const ExperimentOptions& options,
                           const std::string& policyCache) {
  return prepareWorld(worldPath, options, loadPolicyCache(policyCache), policyCache, true);
}

PreparedWorld prepareWorld(const std::string& worldPath, const ExperimentOptions& options, const PolicyCache& cache,
                           const std::string& source, bool warnIfNoneFits) {
  PreparedWorld prepared;
  prepared.world = loadChecked(worldPath, options);
  world::WorldModel& w = prepared.world;
  if (options.adjustWorld) options.adjustWorld(w);
  const auto files = w.files.empty() ? std::vector<std::string>{worldPath} : w.files;
  for (const auto& f : files) prepared.inputHashes.push_back(f + ": " + fingerprint(readText(f)));
  // the run configuration's file is read too (its effective content is the manifest's `config`)
  if (std::error_code ec; !options.config.source.empty() && fs::is_regular_file(options.config.source, ec))
    prepared.inputHashes.push_back(options.config.source + ": " + fingerprint(readText(options.config.source)));

  // The run configuration's partitioner wins over the world's only when it was set (--config/--set).
  const std::vector<world::Partition> parts = compile::makePartitions(w, options.config.partitioner);
  if (options.config.partitionerNamed()) {
    prepared.partitioner = options.config.partitioner.name;
    for (const auto& [key, value] : options.config.partitioner.values.values())  // text unquoted, as the world's
      prepared.partitionerParameters[key] =
          std::holds_alternative<std::string>(value) ? std::get<std::string>(value) : semap::toString(value);
  } else if (w.partitions.empty()) {
    prepared.partitioner = w.partitioner;
    prepared.partitionerParameters = w.partitionerParameters;
  } else {
    prepared.partitioner = "explicit";
  }

  auto backend = options.config.makeInferenceBackend();
  backend->setSeed(Seeder(options.seed).seedFor("inference"));  // a sampling backend's detection tables
  compile::Compiler compiler(w, backend);
  prepared.initialBelief = compiler.initialBelief();
  prepared.partitions.resize(parts.size());
  for (size_t n = 0; n < parts.size(); ++n) {
    try {
      prepared.partitions[n].compiled = compiler.compilePartition(parts[n]);
    } catch (const std::bad_alloc&) {
      // which partition, and how large: "out of memory" alone named neither (audit H)
      throw InputError(
          "out of memory while compiling partition '" + parts[n].name + "' (" +
          std::to_string(static_cast<unsigned long long>(compile::partitionSize(w, parts[n]).statesExact)) +
          " states): split it (`partition NAME { ... }` or `partitions by ...`)");
    }
  }

  size_t reused = 0;
  const Seeder solverSeeds = Seeder(options.seed).child("solver");
  const pomdp::Termination termination = options.config.termination();
  prepared.solves.resize(parts.size());
  for (size_t n = 0; n < parts.size(); ++n) {
    auto& p = prepared.partitions[n];
    const uint64_t seed = solverSeeds.seedFor(parts[n].name);
    p.identity =
        fingerprint(modelFingerprint(p.compiled.model) + "|" + solverIdentityText(options.config, seed));
    auto& info = prepared.solves[n];
    info.partition = parts[n].name;
    info.states = static_cast<size_t>(p.compiled.model.numStates());
    info.actions = static_cast<size_t>(p.compiled.model.numActions());
    info.observations = static_cast<size_t>(p.compiled.model.numObservations());
    auto hit = cache.find(p.identity);
    if (hit != cache.end() && hit->second.policy.numStates == p.compiled.model.numStates()) {
      p.policy = hit->second.policy;
      info.cached = true;
      info.status = "cached";
      info.solvedStatus = hit->second.status;
      info.lowerBound = hit->second.lowerBound;
      info.upperBound = hit->second.upperBound;
      info.seconds = hit->second.seconds;
      info.alphaVectors = p.policy.size();
      ++reused;
      log::info("partition {}: policy cached in {} (same model, solver and parameters), {} vectors", parts[n].name,
                source, info.alphaVectors);
    }
  }
  // policies asked for that fit nothing: say so before minutes of solving
  if (warnIfNoneFits && !cache.empty() && reused == 0)
    log::warn(
        "none of the {} policies in {} fits a partition of this world (another world, model, solver, "
        "parameters or seed): every partition is solved",
        cache.size(), source);
  // Solve the rest in parallel, one solver instance per partition. A memory
  // limit is the process's: when it is passed, every solve still running
  // stops with its best policy so far.
  std::mutex logMutex;
  MemoryWatch memory(options.config.memoryLimitBytes(), termination.cancel);
  pomdp::Termination limits = termination;
  limits.cancel = memory.flag();
  parallel::forEach(0, parts.size(), [&](size_t n) {
    auto& p = prepared.partitions[n];
    auto& info = prepared.solves[n];
    if (info.cached) return;
    auto solver = options.config.makeSolver();
    const pomdp::Model& model = p.compiled.model;
    SolveResult result;
    // the solver's errors name the plugin; the partition is ours to add
    const std::string where = "while solving partition '" + parts[n].name + "': ";
    try {
      result = solver->solve(model, model.initialBelief, limits, solverSeeds.seedFor(parts[n].name));
    } catch (const PluginError& e) {
      throw PluginError::withMessage(e.plugin(), where + e.what());
    } catch (const PrecisionError& e) {
      throw PrecisionError(where + e.what());
    } catch (const ModelError& e) {
      throw ModelError(where + e.what());
    } catch (const InputError& e) {
      throw InputError(where + e.what());
    }
    if (result.status == pomdp::SolveStatus::Failed || result.policy.empty())
      throw PluginError(options.config.solver.name,
                        "could not solve partition '" + parts[n].name + "': " + result.message);
    p.policy = std::move(result.policy);
    info.alphaVectors = p.policy.size();
    info.seconds = result.seconds;
    info.lowerBound = result.lowerBound;
    info.upperBound = result.upperBound;
    info.status = result.status == pomdp::SolveStatus::Cancelled && memory.exceeded() ? std::string("memory_limit")
                                                                                      : pomdp::toString(result.status);
    std::lock_guard<std::mutex> lock(logMutex);
    if (info.status == "memory_limit")
      log::warn(
          "partition {}: the solve stopped at the memory limit (solver.memory = {} MB) after {:.2f} s, with "
          "lower bound {:.4g}",
          parts[n].name, options.config.solve.getReal("memory"), info.seconds, info.lowerBound);
    log::info("partition {}: |S| = {}, {} vectors, {:.2f} s, {}", parts[n].name, info.states, info.alphaVectors,
              info.seconds, info.status);
    // a policy no better than stopping at once, with room above it, will never act
    const double stop = p.compiled.stopValue(model.initialBelief);
    if (result.lowerBound <= stop + 1e-9 && result.upperBound && *result.upperBound > stop + 0.1)
      log::warn("partition {}: the solved policy is worth no more than doing nothing at its start (lower bound "
                "{:.3g}, upper bound {:.3g}), so the robot will not act there; give the solver more trials or "
                "time, or split the partition (partitions by cluster)",
                parts[n].name, result.lowerBound, *result.upperBound);
    else if (result.lowerBound <= stop + 1e-9 && !result.upperBound && result.status != pomdp::SolveStatus::Converged)
      // no upper bound to say whether acting is worth anything (a solve cut
      // before its bounds, or a solver without one): a policy stopped early
      log::warn(
          "partition {}: the solve stopped ({}) after {:.3g} s with a policy worth no more than doing nothing "
          "at its start (lower bound {:.3g}), so the robot may never act there; give the solver more time "
          "(solver.timeout) or trials",
          parts[n].name, info.status, info.seconds, result.lowerBound);
  });
  return prepared;
}

CoordinatorSettings coordinatorSettings(const world::WorldModel& w, const ExperimentOptions& options) {
  CoordinatorSettings s;
  s.seed = options.seed;
  s.task = w.objective.kind == world::Objective::Kind::Task;
  s.carried = w.objective.carried;
  s.target = w.objective.target;
  s.episodeBudget = options.episodeBudget ? *options.episodeBudget
                                          : static_cast<int>(options.config.run.getInt("max_partition_steps"));
  const int steps = static_cast<int>(options.config.run.getInt("steps"));
  s.steps = steps > 0 ? steps : w.scenario ? w.scenario->steps : 0;
  s.decayRate = w.belief.decayRate;
  s.update = options.update;
  return s;
}

PosteriorFunction makePosterior(const world::WorldModel& world, const ExperimentOptions& options, uint64_t seed,
                                std::unique_ptr<compile::Compiler>& keep) {
  if (options.update != GlobalUpdate::Program) return {};
  auto backend = options.config.makeInferenceBackend();
  backend->setSeed(seed);
  keep = std::make_unique<compile::Compiler>(world, backend);
  compile::Compiler* compiler = keep.get();
  return [compiler](const compile::GlobalBelief& prior, const std::vector<compile::Observation>& obs) {
    return compiler->posterior(prior, obs);
  };
}

namespace {

/// The coordinator of one run: its simulator, compiler (for the program posterior) and loop.
struct RunParts {
  world::WorldModel world;  ///< the prepared world with this run's E
  std::unique_ptr<compile::Compiler> compiler;
  std::unique_ptr<sim::Simulator> simulator;
  std::unique_ptr<Coordinator> loop;
};

std::unique_ptr<RunParts> makeRun(const PreparedWorld& prepared, const ExperimentOptions& options,
                                  uint64_t seedIndex) {
  auto run = std::make_unique<RunParts>();
  run->world = prepared.world;
  if (options.errorFactor) run->world.scenario->sensorErrorFactor = *options.errorFactor;
  const Seeder seeder = Seeder(options.seed).child("run").child(std::to_string(seedIndex));
  run->simulator = std::make_unique<sim::Simulator>(run->world, *run->world.scenario, seeder);
  // a sampling backend's posteriors: this run's stream
  PosteriorFunction posterior = makePosterior(run->world, options, seeder.seedFor("inference"), run->compiler);
  CoordinatorSettings settings = coordinatorSettings(run->world, options);
  settings.initialBelief = prepared.initialBelief;
  run->loop = std::make_unique<Coordinator>(run->world, prepared.partitions, *run->simulator, settings, posterior);
  return run;
}

}  // namespace

Trace simulate(const PreparedWorld& prepared, const ExperimentOptions& options, uint64_t seedIndex) {
  auto run = makeRun(prepared, options, seedIndex);
  run->loop->run();
  return run->loop->trace();
}

ExperimentResult runExperiment(const std::string& worldPath, const ExperimentOptions& options) {
  ExperimentResult result;
  std::string out;
  std::string cache;
  if (!options.resume.empty()) {
    if (!fs::exists(options.resume)) throw InputError(options.resume + ": no such checkpoint");
    if (!fs::is_regular_file(options.resume))
      throw InputError(options.resume + ": not a file (--resume takes the run's checkpoint.json)");
    out = options.outDir.empty() ? fs::path(options.resume).parent_path().string() : options.outDir;
    cache = (fs::path(options.resume).parent_path() / "policies.json").string();
  }
  if (!options.policies.empty()) {
    if (!fs::exists(options.policies)) throw InputError(options.policies + ": no such policies file");
    cache = options.policies;
  }
  if (!out.empty()) createOutputFolder(out);
  createGivenOutputFolder(options);
  PreparedWorld prepared = prepareWorld(worldPath, options, cache);
  if (out.empty()) out = defaultOut(options, prepared.world, "run");
  createOutputFolder(out);
  result.outDir = out;
  const int every = static_cast<int>(options.config.run.getInt("checkpoint_every"));
  const bool withPolicies = options.savePolicies || every > 0 || options.stopAfter > 0 || !options.resume.empty();

  auto run = makeRun(prepared, options, 0);
  Coordinator& loop = *run->loop;
  if (!options.resume.empty()) loop.loadCheckpoint(options.resume);  // a refused checkpoint writes nothing
  if (withPolicies) savePolicies(out + "/policies.json", prepared);
  const std::string checkpoint = out + "/checkpoint.json";
  int nextCheckpoint = every > 0 ? (loop.step() / every + 1) * every : -1;
  bool interrupted = false;
  bool checkpointed = false;
  // A macro step that fails (e.g. a plugin's error) ends the run. The loop
  // undoes the failed step, so what stands is the run after its last complete
  // one: written below with a checkpoint to resume from, the manifest marked
  // failed, and the error goes on to the caller.
  bool policiesSaved = withPolicies;
  std::exception_ptr failure;
  std::string failureMessage;
  if (options.beforeLoop) options.beforeLoop();
  try {
    while (!loop.finished()) {
      loop.macroStep();
      if (every > 0 && loop.step() >= nextCheckpoint) {
        loop.saveCheckpoint(checkpoint);
        checkpointed = true;
        nextCheckpoint = (loop.step() / every + 1) * every;
      }
      const bool stopHere = options.stopAfter > 0 && loop.step() >= options.stopAfter;
      if ((stopHere || (options.stopRequested && options.stopRequested())) && !loop.finished()) {
        if (!policiesSaved) savePolicies(out + "/policies.json", prepared);  // a resume needs them
        policiesSaved = true;
        loop.saveCheckpoint(checkpoint);
        checkpointed = interrupted = true;
        break;
      }
    }
  } catch (const Error& e) {
    failure = std::current_exception();
    failureMessage = e.what();
    try {
      if (!policiesSaved) savePolicies(out + "/policies.json", prepared);
      policiesSaved = true;
      loop.saveCheckpoint(checkpoint);
      checkpointed = true;
    } catch (const Error& io) {
      log::warn("no checkpoint after the failure: {}", io.what());
    }
  }
  result.trace = loop.trace();
  result.interrupted = interrupted;
  const auto names = partitionNames(prepared);
  result.summary = summarize(prepared.world, names.size(), result.trace);
  writeStepCsv(out + "/steps.csv", prepared.world, names, result.trace);
  writeBeliefCsv(out + "/beliefs.csv", prepared.world, result.trace);
  writeDecisionCsv(out + "/decisions.csv", names, result.trace);

  nlohmann::json manifest = manifestBase(prepared, options, worldPath);
  manifest["kind"] = "run";
  manifest["steps"] = result.summary.steps;
  manifest["interrupted"] = interrupted;
  manifest["resumed_from"] = options.resume;
  manifest["mean_hellinger"] = result.summary.meanHellinger;
  manifest["task_completed"] = result.summary.taskCompleted;
  manifest["lifted_updates"] = result.summary.liftedUpdates;
  manifest["camera_z"] = result.summary.cameraZ;
  manifest["camera_run_z"] = result.summary.cameraRunZ;
  manifest["camera_looks"] = result.summary.cameraLooks;
  nlohmann::json alarms = nlohmann::json::array();
  for (const auto& a : result.summary.cameraAlarms)
    alarms.push_back({{"step", a.step}, {"z", a.z}, {"looks", a.looks}});
  manifest["camera_alarms"] = alarms;
  if (!result.summary.cameraAlarms.empty())
    log::warn(
        "the camera's answers were less likely than the sensor model predicts, first at step {} (z = {:.1f}): "
        "the true sensor may be worse than the world's sensor block says (summary.txt)",
        result.summary.cameraAlarms.front().step, result.summary.cameraAlarms.front().z);
  manifest["failed"] = static_cast<bool>(failure);
  if (failure) manifest["error"] = failureMessage;
  std::vector<std::string> outputs{"steps.csv", "beliefs.csv", "decisions.csv", "summary.txt"};
  if (policiesSaved) outputs.push_back("policies.json");
  if (checkpointed) outputs.push_back("checkpoint.json");

  std::string text = summaryText(prepared, result.summary, options) + (interrupted ? "interrupted: resume with --resume " + checkpoint + "\n" : "");
  if (failure)
    text +=
        "failed in the macro step after step " + std::to_string(loop.step()) + ": " + failureMessage + "\n" +
        (checkpointed ? "resume from step " + std::to_string(loop.step()) + " with --resume " + checkpoint + "\n" : "");
  writeFileAtomically(out + "/summary.txt", [&](std::ostream& s) { s << text; });
  if (failure) {
    manifest["outputs"] = outputs;
    writeJson(out + "/manifest.json", manifest);
    log::error("the run failed after step {}; its steps until then, summary, manifest{} are in {}", loop.step(),
               checkpointed ? " and a checkpoint to resume from" : "", out);
    std::rethrow_exception(failure);
  }
  if (options.plots) {
    // the run's own scenario and E; the paper's figure it corresponds to, where one does
    const std::string& sc = prepared.world.scenario->name;
    std::ostringstream setting;
    setting << "scenario " << sc << ", E = " << prepared.world.scenario->sensorErrorFactor;
    const std::pair<std::string, std::string> figures = sc == "static"    ? std::pair{"4a", "4b"}
                                                        : sc == "dynamic" ? std::pair{"4c", "4d"}
                                                        : sc == "fig4g"   ? std::pair{"4g", "4g"}
                                                        : sc == "fig4h"   ? std::pair{"4h", "4h"}
                                                                          : std::pair{"", ""};
    auto title = [&](const std::string& figure) {
      return setting.str() + (figure.empty() ? "" : " (cf. Fig. " + figure + ")");
    };
    const auto plots =
        tracePlots(out, prepared.world, names, result.trace, title(figures.first) + "/" + title(figures.second));
    result.plotted = drawPlots(out, plots);
    outputs.insert(outputs.end(), {"hellinger.dat", "values.dat"});
    if (result.plotted)
      outputs.insert(outputs.end(),
                     {"plots.gp", "plots.log", "hellinger.png", "hellinger.svg", "values.png", "values.svg"});
  }
  // last, so that it lists only what this run wrote (no plots with --no-plots or without gnuplot)
  manifest["outputs"] = outputs;
  writeJson(out + "/manifest.json", manifest);
  if (!options.quiet) std::cout << text << "outputs in " << out << "\n";
  return result;
}

std::vector<SweepPoint> runSweep(const std::string& worldPath, const ExperimentOptions& options,
                                 const std::vector<double>& errorFactors, int seeds) {
  if (errorFactors.empty()) throw InputError("the sweep needs at least one error factor");
  if (seeds < 1) throw InputError("the sweep needs at least one seed");
  for (double e : errorFactors)
    if (!(e >= 0) || !std::isfinite(e))
      throw InputError("error factor " + std::to_string(e) + " is not a finite number >= 0");
  ExperimentOptions base = options;
  base.errorFactor.reset();
  createGivenOutputFolder(options);
  PreparedWorld prepared = prepareWorld(worldPath, base, options.policies);
  const std::string out = defaultOut(options, prepared.world, "sweep");
  createOutputFolder(out);

  const size_t runs = errorFactors.size() * static_cast<size_t>(seeds);
  std::vector<Trace> traces(runs);
  parallel::forEach(0, runs, [&](size_t k) {
    ExperimentOptions o = base;
    o.errorFactor = errorFactors[k / static_cast<size_t>(seeds)];
    traces[k] = simulate(prepared, o, k % static_cast<size_t>(seeds));
  });

  std::vector<SweepPoint> points;
  std::ostringstream csv;  // written whole below, once every run's mean is known
  csv << "error_factor,run,mean_hellinger\n" << std::setprecision(10);
  size_t maxSteps = 0;
  for (const auto& t : traces) maxSteps = std::max(maxSteps, t.steps.size());
  std::vector<std::vector<double>> curves(errorFactors.size(), std::vector<double>(maxSteps, 0.0));
  for (size_t e = 0; e < errorFactors.size(); ++e) {
    SweepPoint p;
    p.errorFactor = errorFactors[e];
    for (int s = 0; s < seeds; ++s) {
      const Trace& t = traces[e * static_cast<size_t>(seeds) + static_cast<size_t>(s)];
      const double m = summarize(prepared.world, prepared.partitions.size(), t).meanHellinger;
      p.meanHellinger.push_back(m);
      csv << p.errorFactor << ',' << s << ',' << m << "\n";
      for (size_t k = 0; k < t.steps.size(); ++k) {
        double h = 0;
        for (double v : t.steps[k].hellinger) h += v / static_cast<double>(t.steps[k].hellinger.size());
        curves[e][k] += h / seeds;
      }
    }
    for (double m : p.meanHellinger) p.mean += m / seeds;
    for (double m : p.meanHellinger) p.standardDeviation += (m - p.mean) * (m - p.mean);
    p.standardDeviation = seeds > 1 ? std::sqrt(p.standardDeviation / (seeds - 1)) : 0.0;
    points.push_back(p);
  }
  writeFileAtomically(out + "/sweep.csv", [&](std::ostream& f) { f << csv.str(); });
  writeTableFile(out + "/sweep_summary.csv", [&](std::ostream& s) {
    s << "error_factor,runs,mean_hellinger,sd\n";
    for (const auto& p : points)
      s << p.errorFactor << ',' << seeds << ',' << p.mean << ',' << p.standardDeviation << "\n";
  });
  writeFileAtomically(out + "/sweep_summary.dat", [&](std::ostream& d) {
    d << "# error_factor mean sd\n";
    for (const auto& p : points) d << p.errorFactor << ' ' << p.mean << ' ' << p.standardDeviation << "\n";
  });
  writeFileAtomically(out + "/sweep_curves.dat", [&](std::ostream& c) {
    c << "# step";
    for (double e : errorFactors) c << " E=" << e;
    c << "\n";
    for (size_t k = 0; k < maxSteps; ++k) {
      c << k;
      for (size_t e = 0; e < errorFactors.size(); ++e) c << ' ' << curves[e][k];
      c << "\n";
    }
  });
  nlohmann::json manifest = manifestBase(prepared, options, worldPath);
  manifest["kind"] = "sweep";
  manifest.erase("error_factor");  // the world's E, which no run of the sweep used (audit S)
  manifest["error_factors"] = errorFactors;
  manifest["seeds"] = seeds;
  nlohmann::json res = nlohmann::json::array();
  for (const auto& p : points) res.push_back({{"error_factor", p.errorFactor}, {"mean", p.mean}, {"sd", p.standardDeviation}, {"per_seed", p.meanHellinger}});
  manifest["results"] = res;
  std::vector<std::string> outputs{"sweep.csv", "sweep_summary.csv", "sweep_summary.dat", "sweep_curves.dat"};
  if (options.plots) {
    std::vector<std::string> curveNames;
    for (double e : errorFactors) {
      std::ostringstream n;
      n << "E = " << e;
      curveNames.push_back(n.str());
    }
    // The paper's Figs. 4e and 4f are two object configurations, each swept
    // over E; the scenario names which one this is (fig4e, fig4f).
    const std::string& sc = prepared.world.scenario->name;
    const std::string name =
        "scenario " + sc + (sc.size() > 3 && sc.compare(0, 3, "fig") == 0 ? " (cf. Fig. " + sc.substr(3) + ")" : "");
    const bool plotted =
        drawPlots(out, {{"robustness_mean",
                         name + ": mean Hellinger distance over the run vs. the true error factor E (" +
                             std::to_string(seeds) + " seeds, mean +- sd)",
                         "E",
                         "mean Hellinger distance",
                         "sweep_summary.dat",
                         {"mean Hellinger"},
                         true,
                         true,
                         0,
                         1},
                        {"robustness_curves", name + ": Hellinger distance (mean over objects and seeds) per E", "step",
                         "Hellinger distance", "sweep_curves.dat", curveNames, false, false, 0, 1}});
    if (plotted)
      outputs.insert(outputs.end(), {"plots.gp", "plots.log", "robustness_mean.png", "robustness_mean.svg",
                                     "robustness_curves.png", "robustness_curves.svg"});
  }
  manifest["outputs"] = outputs;  // what this sweep wrote: no plots with --no-plots or without gnuplot
  writeJson(out + "/manifest.json", manifest);
  if (!options.quiet) {
    std::cout << "robustness sweep: " << prepared.world.name << ", scenario " << prepared.world.scenario->name << ", "
              << seeds << " seeds per E\n";
    std::cout << "      E   mean H      sd\n" << std::fixed << std::setprecision(3);
    for (const auto& p : points)
      std::cout << std::setw(7) << p.errorFactor << std::setw(9) << p.mean << std::setw(8) << p.standardDeviation << "\n";
    std::cout << "outputs in " << out << "\n";
  }
  return points;
}

const std::vector<std::string>& sensitivityParameters() {
  static const std::vector<std::string> names{"decay",         "false_positive", "detection", "reference_volume",
                                              "commit_reward", "move_cost",      "budget"};
  return names;
}

namespace {

/// Refuses a --vary value that the world file could not hold: the DSL's
/// limits on the setting it replaces (kernel/src/dsl/check.cpp).
void checkVaryValue(const std::string& parameter, double x) {
  std::ostringstream v;
  v << x;
  const std::string what = "--vary " + parameter + ": " + v.str();
  const bool probability = parameter == "false_positive" || parameter == "detection";
  if (!std::isfinite(x)) throw InputError(what + " is not a finite number");
  if (probability && (x < 0 || x > 1))
    throw InputError(what + " is not a probability: it must lie in [0, 1], as the sensor's '" +
                     std::string(parameter == "detection" ? "detection" : "false positive") + "' in a world file");
  if (parameter == "budget" && (x < 1 || x > 1e9 || x != std::floor(x)))
    throw InputError(what + " is not a whole number of steps in [1, 10^9]");
  if (parameter == "reference_volume" && (x <= 0 || x > 1e6))
    throw InputError(what + " is not a volume in (0, 10^6] litres, as the sensor's 'reference volume'");
  if (parameter == "commit_reward" && (x <= 0 || x > 1e12))
    throw InputError(what + " is not a positive reward (at most 10^12), as the objective's 'commit reward'");
  if ((parameter == "decay" || parameter == "move_cost") && (x < 0 || x > 1e12))
    throw InputError(what + " must lie in [0, 10^12], as the " +
                     std::string(parameter == "decay" ? "belief's 'decay'" : "robot's 'move cost'") + " in a world file");
}

}  // namespace

std::vector<SweepPoint> runSensitivity(const std::string& worldPath, const ExperimentOptions& options,
                                       const std::string& parameter, const std::vector<double>& values, int seeds) {
  const auto& names = sensitivityParameters();
  if (std::find(names.begin(), names.end(), parameter) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError("--vary: unknown parameter '" + parameter + "' (one of " + list + ")");
  }
  if (values.empty()) throw InputError("--vary needs at least one value");
  for (double x : values) checkVaryValue(parameter, x);
  if (seeds < 1) throw InputError("the sensitivity sweep needs at least one seed");
  createGivenOutputFolder(options);
  std::vector<SweepPoint> points;
  std::string out;
  std::vector<std::vector<double>> perValue(values.size());
  nlohmann::json runs = nlohmann::json::array();
  nlohmann::json manifest;
  // the budget changes no model: the house is solved once for every value
  std::optional<PreparedWorld> shared;
  // the policies of --policies, then also each value's: a value that changes
  // no partition's model (the decay is the coordinator's, not the POMDP's)
  // is not solved again
  PolicyCache policies = loadPolicyCache(options.policies);
  std::set<std::string> given;  // the identities --policies holds
  for (const auto& entry : policies) given.insert(entry.first);
  bool givenUsed = false;
  const std::string source = options.policies.empty() ? std::string("an earlier value's solve")
                                                      : options.policies + " or an earlier value's solve";
  for (size_t v = 0; v < values.size(); ++v) {
    const double x = values[v];
    ExperimentOptions o = options;
    if (parameter == "budget") {
      o.episodeBudget = static_cast<int>(std::lround(x));
      if (!shared) shared = prepareWorld(worldPath, o, policies, source, true);
    } else {
      o.adjustWorld = [parameter, x](world::WorldModel& w) {
        if (parameter == "decay") w.belief.decayRate = x;
        if (parameter == "false_positive") w.sensor.falsePositive = x;
        if (parameter == "detection") w.sensor.maxDetection = x;
        if (parameter == "reference_volume") w.sensor.referenceVolume = x;
        if (parameter == "commit_reward") w.objective.commitReward = x;
        if (parameter == "move_cost") w.robot.moveCostPerMetre = x;
      };
    }
    // (the shared world is read in place: a copy per value would copy every policy)
    std::optional<PreparedWorld> own;
    if (!shared) own = prepareWorld(worldPath, o, policies, source, false);
    const PreparedWorld& prepared = shared ? *shared : *own;
    if (!shared) addPolicies(policies, prepared);
    for (const auto& p : prepared.partitions) givenUsed = givenUsed || given.count(p.identity) > 0;
    if (out.empty()) out = defaultOut(options, prepared.world, "sensitivity");
    if (manifest.is_null()) manifest = manifestBase(prepared, options, worldPath);  // the parameter at its value here
    std::vector<Trace> traces(static_cast<size_t>(seeds));
    parallel::forEach(0, traces.size(), [&](size_t k) { traces[k] = simulate(prepared, o, k); });
    SweepPoint p;
    p.errorFactor = x;
    for (const auto& t : traces)
      p.meanHellinger.push_back(summarize(prepared.world, prepared.partitions.size(), t).meanHellinger);
    for (double m : p.meanHellinger) p.mean += m / seeds;
    for (double m : p.meanHellinger) p.standardDeviation += (m - p.mean) * (m - p.mean);
    p.standardDeviation = seeds > 1 ? std::sqrt(p.standardDeviation / (seeds - 1)) : 0.0;
    points.push_back(p);
    runs.push_back({{"value", x}, {"mean", p.mean}, {"sd", p.standardDeviation}, {"per_seed", p.meanHellinger},
                    {"partitions", manifestBase(prepared, o, worldPath)["partitions"]}});
  }
  if (!given.empty() && !givenUsed)
    log::warn(
        "none of the {} policies in {} fits a partition of any value of the sweep (another world, model, "
        "solver, parameters or seed): every partition was solved",
        given.size(), options.policies);
  createOutputFolder(out);
  writeTableFile(out + "/sensitivity.csv", [&](std::ostream& csv) {
    csv << "parameter,value,run,mean_hellinger\n";
    for (const auto& p : points)
      for (size_t s = 0; s < p.meanHellinger.size(); ++s)
        csv << parameter << ',' << p.errorFactor << ',' << s << ',' << p.meanHellinger[s] << "\n";
  });
  writeTableFile(out + "/sensitivity_summary.csv", [&](std::ostream& sum) {
    sum << "parameter,value,runs,mean_hellinger,sd\n";
    for (const auto& p : points)
      sum << parameter << ',' << p.errorFactor << ',' << seeds << ',' << p.mean << ',' << p.standardDeviation << "\n";
  });
  writeFileAtomically(out + "/sensitivity.dat", [&](std::ostream& d) {
    d << "# " << parameter << " mean sd\n";
    for (const auto& p : points) d << p.errorFactor << ' ' << p.mean << ' ' << p.standardDeviation << "\n";
  });
  // every field of a run's manifest (scenario, E, update, inputs, plugins),
  // the partitions' solves per value in `results`
  manifest.erase("partitions");
  manifest["kind"] = "sensitivity";
  manifest["parameter"] = parameter;
  manifest["values"] = values;
  manifest["seeds"] = seeds;
  manifest["results"] = runs;
  std::vector<std::string> outputs{"sensitivity.csv", "sensitivity_summary.csv", "sensitivity.dat"};
  const bool plotted =
      options.plots &&
      drawPlots(out, {{"sensitivity",
                       "mean Hellinger distance vs " + parameter + " (" + std::to_string(seeds) + " seeds, mean +- sd)",
                       parameter,
                       "mean Hellinger distance",
                       "sensitivity.dat",
                       {"mean Hellinger"},
                       true,
                       true,
                       0,
                       1}});
  if (plotted) outputs.insert(outputs.end(), {"plots.gp", "plots.log", "sensitivity.png", "sensitivity.svg"});
  manifest["outputs"] = outputs;
  writeJson(out + "/manifest.json", manifest);
  if (!options.quiet) {
    std::cout << "sensitivity of the mean Hellinger distance to " << parameter << " (" << seeds << " seeds)\n"
              << std::fixed << std::setprecision(3);
    for (const auto& p : points)
      std::cout << std::setw(10) << p.errorFactor << std::setw(9) << p.mean << std::setw(8) << p.standardDeviation
                << "\n";
    std::cout << "outputs in " << out << "\n";
  }
  return points;
}

}  // namespace semap::coordinate
