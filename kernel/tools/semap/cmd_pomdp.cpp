// `semap solve FILE.pomdp` and `semap evaluate FILE.pomdp FILE.policy`:
// POMDP files solved by a solver plugin, and policies scored by simulation.

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <exception>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "semap/core/error.hpp"
#include "semap/core/files.hpp"
#include "semap/core/log.hpp"
#include "semap/core/memory.hpp"
#include "semap/plugin/config.hpp"
#include "semap/plugin/loader.hpp"
#include "semap/pomdp/evaluate.hpp"
#include "semap/pomdp/model_file.hpp"
#include "semap/pomdp/policy_graph.hpp"
#include "semap/pomdp/policy_io.hpp"

namespace semap::cli {
namespace {

std::atomic<bool> interrupted{false};
extern "C" void onInterrupt(int) { interrupted.store(true); }

std::string fixed(double x, int digits = 6) {
  std::ostringstream ss;
  ss << std::setprecision(digits) << x;
  return ss.str();
}

struct SolveArgs {
  std::string file;
  std::string solver;
  std::optional<double> timeout;
  std::optional<double> precision;
  std::optional<int64_t> maxIterations;
  std::optional<double> memory;
  std::optional<std::string> output;
  bool json = false;
  bool progress = false;
};

/// A flag's value out of its range: a usage error (exit 2), as a value
/// CLI11 cannot convert is.
[[noreturn]] void badValue(const std::string& flag, const std::string& why) { throw CLI::ValidationError(flag, why); }

void runSolve(const SolveArgs& args, const GlobalOptions& options) {
  announceSeed(options);
  pomdp::Model model = pomdp::readModelFile(args.file);
  model.validate(1e-6);
  if (args.output) {
    refuseOverwritingInput(*args.output, {args.file}, "-o");
    // before the solve, not after it: a typo in the folder lost the run (audit I)
    refuseUnwritableOutput(*args.output, "-o");
  }

  PluginChoices flags;
  flags.solver = args.solver;
  RunConfig config = runConfigFor(options.configFile, options.overrides, flags);
  pomdp::Termination termination = config.termination();
  if (args.timeout) {
    if (!(*args.timeout > 0)) badValue("--timeout", "must be positive (seconds; inf = no limit)");
    termination.timeLimitSeconds = *args.timeout;
  }
  if (args.precision) {
    if (!(*args.precision >= 0)) badValue("--precision", "must be non-negative");
    termination.precision = *args.precision;
  }
  if (args.maxIterations) {
    if (*args.maxIterations < 0) badValue("--max-iterations", "must be >= 0 (0 = no limit)");
    if (*args.maxIterations > 0) termination.maxIterations = *args.maxIterations;
  }
  double memoryLimit = config.memoryLimitBytes();
  if (args.memory) {
    if (!(*args.memory > 0)) badValue("--memory", "must be positive (MB; inf = no limit)");
    memoryLimit = *args.memory * 1024.0 * 1024.0;
  }
  interrupted.store(false);
  // SIGTERM (timeout, kill, a batch scheduler) stops the solve as Ctrl-C
  // does: with the best policy so far, written and reported
  auto previous = std::signal(SIGINT, onInterrupt);
  auto previousTerm = std::signal(SIGTERM, onInterrupt);
  MemoryWatch memory(memoryLimit, &interrupted);
  termination.cancel = memory.flag();

  std::shared_ptr<Solver> solver = config.makeSolver();
  const bool terminal = isatty(STDERR_FILENO) != 0;
  double lastPrint = -1;
  Solver::ProgressCallback progress;
  if (terminal || args.progress) {
    progress = [&](const SolveProgress& p) {
      if (p.seconds - lastPrint < 0.5 && lastPrint >= 0) return;
      lastPrint = p.seconds;
      std::cerr << std::fixed << std::setprecision(2) << std::setw(8) << p.seconds << " s  lb " << std::setprecision(6)
                << std::defaultfloat << std::setw(12) << p.lowerBound << "  ub " << std::setw(12)
                << (p.upperBound ? fixed(*p.upperBound) : std::string("-")) << "  |Gamma| " << p.alphaVectors
                << "  beliefs " << p.beliefs << "\n";
    };
  }
  SolveResult result = solver->solve(model, model.initialBelief, termination, options.seed, progress);
  std::signal(SIGINT, previous);
  std::signal(SIGTERM, previousTerm);
  // the plugin saw a cancel; say why
  const std::string status = result.status == pomdp::SolveStatus::Cancelled && memory.exceeded()
                                 ? std::string("memory_limit")
                                 : pomdp::toString(result.status);
  if (result.status == pomdp::SolveStatus::Failed)
    throw PluginError(config.solver.name, "the solve failed" + (result.message.empty() ? "" : ": " + result.message));
  // a policy that cannot be written (the disk filled during a long solve)
  // is an error, but the bounds found are still reported first
  std::exception_ptr writeFailure;
  if (args.output) {
    try {
      pomdp::writePolicyFile(result.policy, *args.output, model.name);
    } catch (const Error&) {
      writeFailure = std::current_exception();
    }
  }
  const bool written = args.output && !writeFailure;

  if (args.json) {
    nlohmann::json j;
    j["problem"] = model.name;
    j["file"] = args.file;
    j["solver"] = config.solver.name;
    j["status"] = status;
    j["seconds"] = result.seconds;
    j["iterations"] = result.iterations;
    j["lower_bound"] = result.lowerBound;
    j["upper_bound"] = result.upperBound ? nlohmann::json(*result.upperBound) : nlohmann::json(nullptr);
    j["alpha_vectors"] = result.policy.size();
    j["seed"] = options.seed;
    if (args.output) j["policy"] = written ? nlohmann::json(*args.output) : nlohmann::json(nullptr);
    if (!result.message.empty()) j["message"] = result.message;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << model.name << ": " << config.solver.name << " " << status << " after " << fixed(result.seconds, 4)
              << " s: lower bound " << fixed(result.lowerBound, 8);
    if (result.upperBound) std::cout << ", upper bound " << fixed(*result.upperBound, 8);
    std::cout << ", " << result.policy.size() << " alpha vectors";
    if (written) std::cout << ", policy written to " << *args.output;
    std::cout << "\n";
    if (!result.message.empty()) std::cout << "  " << result.message << "\n";
  }
  if (writeFailure) {
    std::cout.flush();
    std::rethrow_exception(writeFailure);
  }
}

/// The policy file, checked against the model it is to act on.
pomdp::Policy readPolicyFor(const pomdp::Model& model, const std::string& modelFile, const std::string& policyFile) {
  std::string policyModel;
  pomdp::Policy policy = pomdp::readPolicyFile(policyFile, &policyModel);
  if (!policyModel.empty() && policyModel != model.name)
    log::warn("{}: the policy was written for model '{}', {} is '{}'", policyFile, policyModel, modelFile, model.name);
  if (policy.numStates != model.numStates())
    throw InputError(policyFile + ": the policy's vectors have " + std::to_string(policy.numStates) + " entries but " +
                     modelFile + " has " + std::to_string(model.numStates()) + " states");
  for (size_t i = 0; i < policy.size(); ++i)
    if (policy.vectors[i].action >= model.numActions())
      throw InputError(policyFile + ": vector " + std::to_string(i) + " has action " +
                       std::to_string(policy.vectors[i].action) + " but " + modelFile + " has " +
                       std::to_string(model.numActions()) + " actions");
  return policy;
}

struct EvaluateArgs {
  std::string file;
  std::string policy;
  int runs = 1000;
  int horizon = 0;
  std::string scoring = "discounted";
  bool lookahead = false;
  bool json = false;
};

void runEvaluate(const EvaluateArgs& args, const GlobalOptions& options) {
  announceSeed(options);
  pomdp::EvaluateOptions eo;
  eo.scoring = pomdp::parseScoring(args.scoring);
  if (args.runs <= 0) badValue("--runs", "must be positive");
  if (args.horizon < 0) badValue("--horizon", "must be non-negative (0 = automatic)");
  if (args.horizon > 100000000) badValue("--horizon", "must be at most 100000000 steps");
  eo.runs = args.runs;
  eo.horizon = args.horizon;
  eo.seed = options.seed;
  eo.lookahead = args.lookahead;
  pomdp::Model model = pomdp::readModelFile(args.file);
  model.validate(1e-6);
  pomdp::Policy policy = readPolicyFor(model, args.file, args.policy);
  pomdp::EvaluateResult r = pomdp::evaluatePolicy(model, policy, eo);
  if (args.horizon == 0 && r.horizon == pomdp::kMaxDefaultHorizon)
    log::warn(
        "the default horizon is capped at {} steps; the runs may leave out up to {:.3g} of discounted reward "
        "(--horizon H to choose)",
        r.horizon, pomdp::discountedTail(model, r.horizon));
  // what the vectors promise at b0 (a solver's lower bound), beside what the runs measured
  const double promised = policy.value(model.initialBelief);
  if (args.json) {
    nlohmann::json j;
    j["problem"] = model.name;
    j["policy"] = args.policy;
    j["scoring"] = pomdp::toString(r.scoring);
    j["runs"] = r.runs;
    j["horizon"] = r.horizon;
    j["mean"] = r.mean;
    j["ci95"] = r.ci95;
    j["stddev"] = r.stddev;
    j["mean_steps"] = r.meanSteps;
    j["lookahead"] = args.lookahead;
    j["policy_value"] = promised;
    j["seed"] = options.seed;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << model.name << ": mean " << fixed(r.mean) << " +- "
              << (r.runs > 1 ? fixed(r.ci95, 3) : std::string("n/a (one run has no interval)")) << " (95% CI, "
              << pomdp::toString(r.scoring) << ", " << r.runs << " runs, horizon " << r.horizon
              << (args.lookahead ? ", one-step lookahead" : "") << "); the policy's vectors give " << fixed(promised)
              << " at the initial belief\n";
  }
}

struct GraphArgs {
  std::string file;
  std::string policy;
  pomdp::PolicyGraphOptions graph;
  std::optional<std::string> output;
};

void runGraph(const GraphArgs& args) {
  if (args.graph.maxDepth < 0) badValue("--depth", "must be non-negative");
  if (args.graph.maxBranch < 0) badValue("--branch", "must be non-negative (0 = every observation)");
  if (!(args.graph.minProbability >= 0 && args.graph.minProbability <= 1)) badValue("--min-prob", "must be in [0, 1]");
  if (args.graph.maxNodes < 1) badValue("--max-nodes", "must be positive");
  pomdp::Model model = pomdp::readModelFile(args.file);
  model.validate(1e-6);
  const pomdp::Policy policy = readPolicyFor(model, args.file, args.policy);
  if (args.output) {
    refuseOverwritingInput(*args.output, {args.file, args.policy}, "-o");
    refuseUnwritableOutput(*args.output, "-o");
  }
  const pomdp::PolicyGraph graph = pomdp::buildPolicyGraph(model, policy, model.initialBelief, args.graph);
  std::ostringstream dot;
  pomdp::writePolicyGraphDot(model, graph, dot);
  if (args.output) {
    writeFileAtomically(*args.output, [&](std::ostream& out) { out << dot.str(); });
  } else {
    std::cout << dot.str();
  }
  std::cerr << model.name << ": " << graph.nodes.size() << " beliefs, " << graph.edges.size() << " edges";
  if (graph.droppedProbability > 0)
    std::cerr << "; at most " << fixed(graph.droppedProbability, 3)
              << " of a node's observation probability left unfollowed (--branch, --min-prob)";
  if (graph.truncated) std::cerr << "; stopped at --max-nodes " << args.graph.maxNodes;
  std::cerr << (args.output ? "; written to " + *args.output : std::string()) << "\n";
}

}  // namespace

void registerPomdpCommands(CLI::App& app, GlobalOptions& options) {
  auto solveArgs = std::make_shared<SolveArgs>();
  CLI::App* solve = app.add_subcommand("solve", "Solve a POMDP file (.pomdp or .pomdpx) with a solver plugin");
  solve
      ->add_option("file", solveArgs->file, "the POMDP file: Cassandra .pomdp or POMDPX (by extension or an XML start)")
      ->required()
      ->check(inputFile());
  solve->add_option("--solver", solveArgs->solver, "solver plugin (default: the run config's, sarsop)");
  solve->add_option("--timeout", solveArgs->timeout, "time limit in seconds (SARSOP's --timeout)");
  solve->add_option("--precision", solveArgs->precision, "target gap at the initial belief (SARSOP's --precision)");
  solve->add_option("--max-iterations", solveArgs->maxIterations, "iteration limit");
  solve->add_option("--memory", solveArgs->memory,
                    "stop with the best policy so far when this process's resident memory passes this many MB "
                    "(SARSOP's --memory)");
  solve->add_option("-o,--output", solveArgs->output, "write the policy (SARSOP .policy XML) to this file");
  solve->add_flag("--json", solveArgs->json, "print one JSON object at the end");
  solve->add_flag("--progress", solveArgs->progress,
                  "print progress lines (time, bounds, |Gamma|, beliefs) on stderr even when it is not a terminal, "
                  "e.g. into a log");
  solve->callback([solveArgs, &options] { runSolve(*solveArgs, options); });

  auto evalArgs = std::make_shared<EvaluateArgs>();
  CLI::App* evaluate =
      app.add_subcommand("evaluate", "Estimate a policy's value on a POMDP file (.pomdp or .pomdpx) by simulation");
  evaluate
      ->add_option("file", evalArgs->file, "the POMDP file: Cassandra .pomdp or POMDPX (by extension or an XML start)")
      ->required()
      ->check(inputFile());
  evaluate->add_option("policy", evalArgs->policy, "the .policy file")->required()->check(inputFile());
  evaluate->add_option("--runs", evalArgs->runs, "number of simulated runs")->capture_default_str();
  evaluate->add_option("--horizon", evalArgs->horizon, "steps per run (0 = until the discounted tail < 0.01)")
      ->capture_default_str();
  evaluate
      ->add_option("--scoring", evalArgs->scoring,
                   "discounted, or episodic (a run ends on arrival in a goal state that resets the agent, as "
                   "hallway's: the Perseus/PBVI papers' protocol)")
      ->check(CLI::IsMember({"discounted", "episodic"}))
      ->capture_default_str();
  evaluate->add_flag("--lookahead", evalArgs->lookahead,
                     "act by one step of lookahead on the policy's value function instead of the best vector's action");
  evaluate->add_flag("--json", evalArgs->json, "print one JSON object");
  evaluate->callback([evalArgs, &options] { runEvaluate(*evalArgs, options); });

  auto graphArgs = std::make_shared<GraphArgs>();
  CLI::App* graph = app.add_subcommand(
      "graph", "Draw what a policy does from the initial belief as a Graphviz graph (SARSOP's polgraph)");
  graph->add_option("file", graphArgs->file, "the POMDP file: Cassandra .pomdp or POMDPX")
      ->required()
      ->check(inputFile());
  graph->add_option("policy", graphArgs->policy, "the .policy file")->required()->check(inputFile());
  graph->add_option("--depth", graphArgs->graph.maxDepth, "actions to unfold from the initial belief")
      ->capture_default_str();
  graph
      ->add_option("--branch", graphArgs->graph.maxBranch, "the most likely observations followed per belief (0 = all)")
      ->capture_default_str();
  graph
      ->add_option("--min-prob", graphArgs->graph.minProbability, "observations less likely than this are not followed")
      ->capture_default_str();
  graph->add_option("--max-nodes", graphArgs->graph.maxNodes, "stop adding beliefs past this many")
      ->check(wholeNumber(1))
      ->capture_default_str();
  graph->add_option("-o,--output", graphArgs->output, "write the dot text to this file (default: stdout)");
  graph->callback([graphArgs] { runGraph(*graphArgs); });
}

}  // namespace semap::cli
