// `semap run`: the paper's experiments (a coordinated run against the
// simulated house, or the robustness sweep over the true error factor E).

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <future>
#include <iostream>
#include <limits>
#include <sstream>
#include <utility>

#include "commands.hpp"
#include "semap/coordinate/experiment.hpp"
#include "semap/coordinate/online.hpp"
#include "semap/core/error.hpp"
#include "semap/dsl/loader.hpp"

namespace semap::cli {

namespace {

struct RunOptions {
  std::string world;
  std::string out;
  std::string scenario;
  double errorFactor = -1;  // < 0: not given (the scenario's)
  int budget = 0;
  std::string update = "program";
  std::string resume;
  std::string policies;
  int stopAfter = 0;
  bool savePolicies = false;
  bool noPlots = false;
  bool overwrite = false;
  bool quiet = false;
  std::string sweep;
  std::string vary;
  int seeds = 0;
};

std::vector<double> parseList(const std::string& text) {
  std::vector<double> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    try {
      size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError("a number list: '" + item + "' is not a number (expected e.g. 1,1.5,2,3)");
    }
  }
  return out;
}

/// The root seed: --seed, else the scenario's own `seed` (noted in `from`), else the fixed default (kDefaultSeed).
uint64_t chooseSeed(const GlobalOptions& global, const RunOptions& run, const RunConfig& config, std::string& from) {
  if (global.seedGiven) return global.seed;
  DiagnosticSink sink;
  dsl::LoadOptions load;
  load.scenario = run.scenario;
  load.partitionsReplaced = config.partitionerNamed();
  const auto w = dsl::loadWorld(run.world, sink, load);
  if (sink.hasErrors()) throw InputError(sink.renderToString());
  if (w.scenario && w.scenario->seedGiven) {
    from = "scenario " + w.scenario->name + "'s";
    return w.scenario->seed;
  }
  return global.seed;
}

/// The signal that asked `semap run` or `semap online` to stop (SIGINT, SIGTERM), or 0.
volatile std::sig_atomic_t stopSignal = 0;

extern "C" void onStopSignal(int signal) { stopSignal = signal; }

/// From the loop's start on (`online`: the hello line), SIGINT and SIGTERM end
/// the run gracefully: `run` stops after the macro step under way, `online`'s
/// wait for an answer stops, and the record is written. The handler is
/// one-shot (SA_RESETHAND): a second signal ends semap at once.
void stopGracefullyOnSignals() {
  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // no SA_RESTART: a blocked read returns EINTR
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

void registerRunCommands(CLI::App& app, GlobalOptions& options) {
  auto run = std::make_shared<RunOptions>();
  auto* cmd = app.add_subcommand("run", "run an experiment: solve every partition, coordinate the robot in the "
                                        "simulated house, write traces, a manifest and plots");
  cmd->add_option("world", run->world, "the world file with a scenario (e.g. examples/apartment/static.world)")
      ->required()
      ->check(inputFile());
  cmd->add_option("--out", run->out, "output folder (default runs/<world>-<scenario>-s<seed>-<time>)");
  cmd->add_option("--scenario", run->scenario, "scenario to run (default: the file's first)");
  cmd->add_option("--error-factor", run->errorFactor,
                  "true sensor error rates = E x the modelled ones (miss and false-positive rates; 0: the camera "
                  "sees every object in range and nothing else; default: the scenario's; at most 1e12, as in a "
                  "world file)")
      ->check(finiteNonNegative(1e12));
  cmd->add_option("--budget", run->budget, "steps a partition's policy keeps control (overrides run.max_partition_steps)")
      ->check(finitePositive());
  cmd->add_option("--update", run->update, "global belief update: program (inference with evidence) or lift (Eq. 13)")
      ->check(CLI::IsMember({"program", "lift"}))
      ->capture_default_str();
  cmd->add_option("--resume", run->resume, "continue from a checkpoint.json (same world, config and seed)")
      ->check(inputFile());
  cmd->add_option("--policies", run->policies,
                  "reuse the policies of a policies.json where model, solver and parameters match")
      ->check(inputFile());
  cmd->add_option("--stop-after", run->stopAfter,
                  "stop at the end of the episode that reaches step N, leaving a checkpoint (as if interrupted)")
      ->check(finitePositive());
  cmd->add_flag("--save-policies", run->savePolicies,
                "write policies.json (every alpha vector; written anyway when checkpointing) for a later --policies");
  cmd->add_flag("--overwrite", run->overwrite, "write into an --out folder that already holds a run");
  cmd->add_flag("--no-plots", run->noPlots, "do not draw plots");
  cmd->add_flag("--quiet", run->quiet, "no summary on stdout");
  auto* sweep =
      cmd->add_option("--sweep-error", run->sweep,
                      "robustness sweep: comma-separated error factors, e.g. 1,1.5,2,3 (each as --error-factor)")
          ->check(CLI::Validator(
              [](std::string& text) {  // each factor as --error-factor takes it: a usage error (exit 2)
                std::stringstream s(text);
                for (std::string item; std::getline(s, item, ',');) {
                  const std::string why = finiteNonNegative(1e12)(item);
                  if (!why.empty()) return why;
                }
                return std::string();
              },
              "E1,E2,..."));
  auto* vary = cmd->add_option("--vary", run->vary,
                               "sensitivity sweep: PARAM=V1,V2,... with PARAM one of decay, false_positive, detection, "
                               "reference_volume (litres), commit_reward, move_cost, budget");
  vary->excludes(sweep);
  cmd->add_option("--seeds", run->seeds, "sweep: seeds per error factor or value (default run.runs, 4)")
      ->check(finitePositive());
  cmd->callback([run, &options, sweep, vary] {
    if (sweep->count() > 0 && run->sweep.empty()) throw CLI::ValidationError("--sweep-error", "needs at least one error factor");
    if (vary->count() > 0 && run->vary.empty()) throw CLI::ValidationError("--vary", "needs PARAM=V1,V2,...");
    if (run->seeds > 0 && sweep->count() == 0 && vary->count() == 0)
      throw CLI::ValidationError("--seeds",
                                 "applies to a sweep (--sweep-error, --vary); one run has one seed (--seed)");
    coordinate::ExperimentOptions o;
    // --budget is run.max_partition_steps: the printed configuration (manifests) holds it
    auto overrides = options.overrides;
    if (run->budget > 0) overrides.push_back("run.max_partition_steps=" + std::to_string(run->budget));
    o.config = runConfigFor(options.configFile, overrides);
    o.scenario = run->scenario;
    if (run->errorFactor >= 0) o.errorFactor = run->errorFactor;
    o.update = coordinate::parseGlobalUpdate(run->update);
    o.outDir = run->out;
    o.resume = run->resume;
    o.overwrite = run->overwrite;
    o.policies = run->policies;
    o.stopAfter = run->stopAfter;
    o.savePolicies = run->savePolicies;
    o.plots = !run->noPlots;
    o.quiet = run->quiet;
    GlobalOptions chosen = options;
    chosen.seed = chooseSeed(options, *run, o.config, chosen.seedFrom);
    o.seed = chosen.seed;
    if (!run->quiet) announceSeed(chosen);  // the manifest records it; --quiet runs are scripted
    const int sweepSeeds = run->seeds > 0 ? run->seeds : static_cast<int>(o.config.run.getInt("runs"));
    if (!run->vary.empty()) {
      const auto eq = run->vary.find('=');
      if (eq == std::string::npos) throw InputError("--vary: expected PARAM=V1,V2,... (e.g. decay=0.005,0.01,0.02)");
      coordinate::runSensitivity(run->world, o, run->vary.substr(0, eq), parseList(run->vary.substr(eq + 1)),
                                 sweepSeeds);
    } else if (sweep->count() > 0) {
      const int seeds = sweepSeeds;
      coordinate::runSweep(run->world, o, parseList(run->sweep), seeds);
    } else {
      o.beforeLoop = [] {
        stopSignal = 0;
        stopGracefullyOnSignals();
      };
      o.stopRequested = [] { return stopSignal != 0; };
      const auto result = coordinate::runExperiment(run->world, o);
      if (result.interrupted && stopSignal != 0) {
        std::cerr << "semap run: stopped by a signal after step " << result.summary.steps << "; resume with --resume "
                  << result.outDir << "/checkpoint.json\n";
        options.exitStatus = 128 + static_cast<int>(stopSignal);
      }
    }
  });
}

namespace {

/// Seconds > 0, or inf (none); anything else is a usage error (exit 2), as other flags' values are.
double parseAnswerTimeout(const std::string& text) {
  double v = 0;
  if (text == "inf") return std::numeric_limits<double>::infinity();
  if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || !(v > 0))
    throw CLI::ValidationError("--answer-timeout", "'" + text + "' is not a number of seconds > 0 (or inf: no limit)");
  return v;
}

/// Opens the requests' file or named pipe. A pipe whose reader is not there
/// yet blocks the open: say what semap waits for, once, instead of hanging
/// silently (the robot opens the requests first, then the answers).
void openRequests(std::ofstream& out, const std::string& path) {
  const int probe = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (probe >= 0) {
    ::close(probe);
  } else if (errno == ENXIO) {  // a named pipe with no reader
    std::cerr << "semap online: waiting for the robot to open " << path
              << " for reading (it opens the requests first, then the answers)\n";
  }
  out.open(path);
  if (!out) throw InputError(path + ": cannot write");
}

/// Opens the answers' file or named pipe. A pipe blocks the open until the
/// robot opens it for writing: when that takes more than half a second, say
/// what semap waits for (the requests' side says the same).
int openAnswers(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISFIFO(st.st_mode)) return ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  // errno is the opening thread's: it comes back with the descriptor, for the caller's message
  auto opened = std::async(std::launch::async, [&path] {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    return std::make_pair(fd, errno);
  });
  if (opened.wait_for(std::chrono::milliseconds(500)) == std::future_status::timeout)
    std::cerr << "semap online: waiting for the robot to open " << path << " for writing\n";
  const auto [fd, error] = opened.get();
  errno = error;
  return fd;
}

}  // namespace

void registerOnlineCommand(CLI::App& app, GlobalOptions& options) {
  struct Online {
    std::string world, input, output, update = "program", policies, savePolicies, out, answerTimeout = "600";
    int steps = 0, budget = 0;
    bool overwrite = false;
  };
  auto on = std::make_shared<Online>();
  auto* cmd = app.add_subcommand(
      "online",
      "drive a robot outside semap (e.g. a ROS node) with the paper's loop: JSON requests (move, look, "
      "grasp, place) one per line on stdout, one JSON answer per line on stdin (docs/experiments.md)");
  cmd->add_option("world", on->world, "the world file (a scenario is not needed: the house is real)")
      ->required()
      ->check(inputFile());
  cmd->add_option("--steps", on->steps,
                  "stop after this many steps (default run.steps, else the scenario's, else "
                  "until the input ends)")
      ->check(finitePositive());
  cmd->add_option("--budget", on->budget,
                  "steps a partition's policy keeps control (overrides run.max_partition_steps)")
      ->check(finitePositive());
  cmd->add_option("--update", on->update, "global belief update: program (inference with evidence) or lift (Eq. 13)")
      ->check(CLI::IsMember({"program", "lift"}))
      ->capture_default_str();
  cmd->add_option("--policies", on->policies, "reuse the policies of a policies.json (semap run --save-policies)")
      ->check(inputFile());
  cmd->add_option("--save-policies", on->savePolicies,
                  "write the solved policies to this file, for a later --policies");
  cmd->add_option("--input", on->input, "read the answers from this file or named pipe instead of stdin")
      ->check(inputFile());
  cmd->add_option("--output", on->output, "write the requests to this file or named pipe instead of stdout");
  cmd->add_option("--answer-timeout", on->answerTimeout,
                  "seconds to wait for each answer before the run ends with an error (inf: for ever)")
      ->capture_default_str();
  cmd->add_option("--out", on->out,
                  "keep a record of the run in this folder: transcript.jsonl (every line, timed), steps.csv, "
                  "decisions.csv, manifest.json");
  cmd->add_flag("--overwrite", on->overwrite, "write the record into a folder that already holds a run");
  cmd->callback([on, &options] {
    const double answerTimeout = parseAnswerTimeout(on->answerTimeout);
    // a robot's side that goes away makes the next write fail (StreamClosed), not kill semap
    std::signal(SIGPIPE, SIG_IGN);
    coordinate::ExperimentOptions o;
    auto overrides = options.overrides;
    if (on->budget > 0) overrides.push_back("run.max_partition_steps=" + std::to_string(on->budget));
    o.config = runConfigFor(options.configFile, overrides);
    o.update = coordinate::parseGlobalUpdate(on->update);
    o.policies = on->policies;
    o.seed = options.seed;
    std::ofstream outFile;
    // requests first, then answers: a robot that opens them in the same order
    // never deadlocks on two named pipes
    if (!on->output.empty()) openRequests(outFile, on->output);
    int inFd = STDIN_FILENO;
    if (!on->input.empty()) {
      inFd = openAnswers(on->input);
      if (inFd < 0) throw InputError(on->input + ": cannot read (" + std::strerror(errno) + ")");
    }
    struct CloseInput {
      int fd;
      ~CloseInput() {
        if (fd != STDIN_FILENO) ::close(fd);
      }
    } closeInput{inFd};
    coordinate::FdAnswers answers(inFd, &stopSignal);
    coordinate::OnlineOptions online;
    online.steps = on->steps;
    if (!on->input.empty()) online.inputName = on->input;
    online.savePolicies = on->savePolicies;
    online.answerTimeout = answerTimeout;
    online.stop = &stopSignal;
    online.outDir = on->out;
    online.outputName = on->output.empty() ? "<stdout>" : on->output;
    online.overwrite = on->overwrite;
    // the hello line comes after compiling and solving, which may take minutes:
    // say so, and when it is ready (policies reused from --policies are not solved)
    const auto started = std::chrono::steady_clock::now();
    const double limit = o.config.termination().timeLimitSeconds;
    std::cerr << "semap online: compiling " << on->world << " and solving its partitions' policies"
              << (std::isfinite(limit) ? fmt::format(" (each solve stops within {:g} s, solver.timeout)", limit)
                                       : std::string())
              << "; the hello line follows\n";
    online.onReady = [started] {
      std::cerr << fmt::format("semap online: ready after {:.1f} s\n",
                               std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
      stopGracefullyOnSignals();
    };
    const auto result = coordinate::runOnline(on->world, o, answers, on->output.empty() ? std::cout : outFile, online);
    const char* why = result.reason == "input_closed"     ? " (the robot's side closed its stream)"
                      : result.reason == "output_closed"  ? " (the robot's side stopped reading the requests)"
                      : result.reason == "interrupted"    ? " (stopped by a signal)"
                      : result.reason == "task_completed" ? " (the task is done)"
                                                          : "";
    std::cerr << "online: ended after step " << result.steps << " (the last complete one)" << why
              << (result.outDir.empty() ? "" : "; its record is in " + result.outDir) << "\n";
    if (result.interrupted) options.exitStatus = 128 + (stopSignal ? static_cast<int>(stopSignal) : SIGINT);
  });
}

}  // namespace semap::cli
