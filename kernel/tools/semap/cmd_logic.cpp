// `semap prob FILE.pl`: ground a ProbLog program and print each query's
// probability the way `problog` does (`query:\tprobability`); with --mpe its
// most probable explanation (`problog mpe`), with --sample N possible worlds
// drawn from it (`problog sample`), with --dt DTProbLog's decisions, with
// --lfi the parameters learnt from examples (`problog lfi`).

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "semap/core/diagnostics.hpp"
#include "semap/core/files.hpp"
#include "semap/core/seeder.hpp"
#include "semap/logic/engine.hpp"
#include "semap/logic/learning.hpp"
#include "semap/plugin/config.hpp"
#include "semap/plugin/loader.hpp"
#include "semap/plugin/parameters.hpp"

namespace semap::cli {

namespace {

struct ProbOptions {
  std::string file;
  std::string backend;  ///< empty: the run config's ([inference] name, default exact)
  std::optional<int64_t> samples;  ///< --samples; unset: the backend's own
  bool printGround = false;
  bool exportProblog = false;
  bool stats = false;
  bool json = false;
  bool mpe = false;
  bool dt = false;                      ///< --dt: DTProbLog's decisions of highest expected utility
  std::string search = "auto";          ///< --dt: exhaustive, local, or auto (exhaustive up to 16 decisions)
  std::optional<int64_t> sampleWorlds;  ///< --sample N
  std::string lfi;                      ///< --lfi EXAMPLES: learn the t(...) parameters
  int64_t lfiIterations = static_cast<int64_t>(logic::LearningOptions{}.maxIterations);
  double lfiDelta = logic::LearningOptions{}.minImprovement;
  std::string outputModel;  ///< -O FILE: the learned model
  size_t maxAnswers = logic::GroundingOptions{}.maxAnswers;
};

// one JSON object on a line of its own (bytes that are not UTF-8 replaced)
void printJson(const nlohmann::json& j) {
  std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

std::string formatProbability(double p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", p);
  return buf;
}

// `problog mpe`: the most probable world where the evidence holds; its
// queries' values (every fact's, without queries) and P(world)
void printExplanation(const ProbOptions& po, const std::string& backendName, const logic::GroundProgram& gp,
                      InferenceBackend& backend) {
  // loaded backends are guarded, and the guard has the interface: it says
  // itself when the plugin behind it lacks it
  auto* explainer = dynamic_cast<ExplanationBackend*>(&backend);
  if (!explainer)
    throw InputError("the inference backend '" + backendName + "' does not compute most probable explanations");
  backend.prepare(gp);
  const Explanation mpe = explainer->mostProbableExplanation({}, true);
  const std::vector<char> values = logic::nodeValues(gp, mpe.facts);
  std::vector<std::pair<std::string, bool>> shown;
  if (!gp.queries.empty()) {
    for (const logic::Query& q : gp.queries) shown.emplace_back(q.name, logic::literalHolds(values, q.literal));
  } else {
    for (size_t f = 0; f < gp.facts.size(); ++f) shown.emplace_back(gp.facts[f].name, mpe.facts[f] != 0);
  }
  const double probability = std::exp(mpe.logProbability);
  if (po.json) {
    nlohmann::json j;
    j["file"] = po.file;
    j["backend"] = backendName;
    j["task"] = "mpe";
    j["probability"] = probability;
    j["log_probability"] = mpe.logProbability;
    nlohmann::json atoms = nlohmann::json::array();
    for (const auto& [name, value] : shown) atoms.push_back({{"atom", name}, {"value", value}});
    j["atoms"] = atoms;
    nlohmann::json facts = nlohmann::json::array();
    for (size_t f = 0; f < gp.facts.size(); ++f)  // index: a probabilistic clause's facts share its head's name
      facts.push_back({{"fact", gp.facts[f].name}, {"index", f}, {"value", mpe.facts[f] != 0}});
    j["facts"] = facts;
    printJson(j);
    return;
  }
  for (const auto& [name, value] : shown) std::cout << (value ? "" : "\\+") << name << "\n";
  std::cout << "% Probability: " << formatProbability(probability) << "\n";
}

// `problog sample`: N worlds drawn from the program; evidence by rejection
void printSamples(const ProbOptions& po, const GlobalOptions& options, const logic::GroundProgram& gp) {
  const auto n = static_cast<uint64_t>(*po.sampleWorlds);
  announceSeed(options);
  Rng rng = Seeder(options.seed).stream("prob-sample");
  // a bound on the draws, so that evidence of tiny probability ends with a
  // message instead of running on: P(e) below 1/1000 is better served by
  // marginals, which condition exactly
  const uint64_t maxDraws = std::max<uint64_t>(1000000, 1000 * n);
  nlohmann::json samples = nlohmann::json::array();
  uint64_t accepted = 0, draws = 0;
  while (accepted < n) {
    if (draws == maxDraws) {
      if (po.json)  // what was drawn, as the text output has printed it
        printJson({{"file", po.file},
                   {"task", "sample"},
                   {"seed", options.seed},
                   {"draws", draws},
                   {"complete", false},
                   {"samples", samples}});
      std::ostringstream os;
      os << "--sample: " << accepted << " of " << draws << " drawn worlds satisfied the evidence (P(evidence) ~ "
         << static_cast<double>(accepted) / static_cast<double>(draws) << "), short of " << n
         << "; compute the marginals instead (without --sample), which condition on the evidence exactly";
      throw ModelError(os.str());
    }
    ++draws;
    const std::vector<char> world = logic::sampleWorld(gp, rng);
    const std::vector<char> values = logic::nodeValues(gp, world);
    bool ok = true;
    for (const logic::EvidenceItem& e : gp.evidence) ok = ok && logic::literalHolds(values, e.literal) == e.value;
    if (!ok) continue;
    ++accepted;
    if (po.json) {
      nlohmann::json queries = nlohmann::json::object();
      for (const logic::Query& q : gp.queries) queries[q.name] = logic::literalHolds(values, q.literal);
      samples.push_back({{"queries", queries}, {"probability", std::exp(logic::worldLogProbability(gp, world))}});
    } else {
      for (const logic::Query& q : gp.queries)
        if (logic::literalHolds(values, q.literal)) std::cout << q.name << ".\n";
      std::cout << "----\n";
    }
  }
  if (po.json) {
    nlohmann::json j;
    j["file"] = po.file;
    j["task"] = "sample";
    j["seed"] = options.seed;
    j["draws"] = draws;
    j["complete"] = true;
    j["samples"] = samples;
    printJson(j);
  }
}

// P(evidence) = 0 from the backend: said at the program's evidence clauses,
// as ProbLog2's InconsistentEvidenceError (the backend knows literals, not lines)
// `e` (evidence of probability 0, or too unlikely for a sampler to meet) at
// the program's evidence clauses: the first one whose predicate the message
// names ("evidence(calls(mary),true)"), or the first, with notes at the rest.
template <class E>
[[noreturn]] void sayWhereTheEvidenceIs(const logic::Program& program, const E& e, const std::string& errorName) {
  std::vector<logic::Program::Mention> evidence;
  for (const auto& m : program.mentions())
    if (m.directive == "evidence") evidence.push_back(m);
  if (evidence.empty()) throw e;  // evidence passed in another way: nothing to point at
  const std::string what = e.what();
  size_t first = 0;
  for (size_t i = 0; i < evidence.size(); ++i) {
    const std::string named = "evidence(" + evidence[i].name;
    const size_t at = what.find(named);
    const char next = at == std::string::npos || at + named.size() >= what.size() ? '\0' : what[at + named.size()];
    if (next == '(' || next == ',') {
      first = i;
      break;
    }
  }
  DiagnosticSink sink;
  std::set<std::string> files;
  for (const auto& m : evidence)
    if (files.insert(m.location.file).second) sink.addSourceIfReadable(m.location.file);
  sink.error(evidence[first].location, what + " (" + errorName + ")");
  constexpr size_t kMostNotes = 8;
  size_t notes = 0;
  for (size_t i = 0; i < evidence.size(); ++i)
    if (i != first && notes++ < kMostNotes) sink.note(evidence[i].location, "evidence given here");
  if (notes > kMostNotes)
    sink.note(evidence[first].location, std::to_string(notes - kMostNotes) + " more evidence clauses");
  throw logic::LogicError(errorName, sink.renderMessage());
}

// The utilities of a DTProbLog program: its utility(Atom, Value) facts and,
// when it has utility rules (utility(buys(P), 5) :- person(P).), every
// answer of utility(A, V), grounded once. Each answer must hold for certain
// (a utility is a number, not a lottery: put a condition in the atom) and
// have a number for V.
std::vector<logic::Program::Utility> decisionUtilities(const ProbOptions& po, logic::Program& program,
                                                       const logic::GroundingOptions& grounding) {
  std::vector<logic::Program::Utility> facts = program.utilities();  // checks the facts' form
  const std::vector<SourceLocation> rules = program.utilityRules();
  if (rules.empty()) return facts;
  program.addQuery("utility(Atom, Value)");
  const logic::GroundProgram answers = program.ground(grounding);
  // an answer's error points at its rule: the one there is, or the list
  auto where = [&] {
    if (rules.size() == 1) return rules[0].str() + ": error: --dt:";
    std::string list;
    for (size_t i = 0; i < rules.size() && i < 4; ++i)
      list += (i ? ", " : "") + std::to_string(rules[i].line) + ":" + std::to_string(rules[i].column);
    if (rules.size() > 4) list += " and " + std::to_string(rules.size() - 4) + " more";
    return po.file + ": error: --dt (from one of the utility rules at " + list + "):";
  };
  std::vector<logic::Program::Utility> out;
  const std::string prefix = "utility(";
  for (const auto& q : answers.queries) {
    if (q.name.compare(0, prefix.size(), prefix) != 0 || q.name.back() != ')') continue;
    // utility(ATOM,VALUE): VALUE is the text after the last comma, since a number has none
    const size_t comma = q.name.rfind(',');
    if (comma == std::string::npos || comma < prefix.size()) continue;
    const std::string atom = q.name.substr(prefix.size(), comma - prefix.size());
    const std::string value = q.name.substr(comma + 1, q.name.size() - comma - 2);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v))
      throw logic::LogicError("InvalidValue",
                              where() + " the utility " + q.name + " has no number for its value (InvalidValue)");
    // the atom must be callable: not a number, a string or a variable (as ProbLog prints them)
    std::strtod(atom.c_str(), &end);
    const bool number = !atom.empty() && end == atom.c_str() + atom.size();
    if (atom.empty() || number || atom.front() == '"' || atom.front() == '_' ||
        std::isupper(static_cast<unsigned char>(atom.front())))
      throw logic::LogicError("InvalidValue", where() + " the utility " + q.name +
                                                  " does not score an atom: utility(Atom, Value) needs a "
                                                  "callable Atom (InvalidValue)");
    if (q.literal != logic::GroundProgram::trueLiteral())
      throw logic::LogicError("InvalidValue",
                              where() + " the utility " + q.name +
                                  " does not hold for certain: a utility rule's body must be certain; put a "
                                  "probabilistic condition in the atom instead, e.g. utility(dry_and_warm, 20) "
                                  "with dry_and_warm :- dry, warm. (InvalidValue)");
    out.push_back(logic::Program::Utility{atom, atom, v, {}});
  }
  return out;
}

// `problog dt`: the assignment of the decision facts of highest expected
// utility, EU = sum over utility(u, v) of v * P(u | evidence). Every
// assignment up to kExhaustiveDecisions decisions; above, coordinate ascent
// from all false (a local optimum, said on stderr), as ProbLog2's `-s local`.
void printDecisions(const ProbOptions& po, const logic::Program& program,
                    const std::vector<logic::Program::Utility>& utilities, const logic::GroundProgram& gp,
                    InferenceBackend& backend) {
  constexpr size_t kExhaustiveDecisions = 16;
  std::vector<int> query(utilities.size(), -1);
  for (size_t u = 0; u < utilities.size(); ++u)
    for (size_t q = 0; q < gp.queries.size(); ++q)
      if (gp.queries[q].name == utilities[u].name) query[u] = static_cast<int>(q);
  // the facts the utilities and the evidence depend on
  std::vector<char> reached(gp.nodes.size(), 0), relevant(gp.facts.size(), 0);
  std::vector<int32_t> stack;
  auto reach = [&](logic::Literal l) {
    const int32_t v = logic::nodeOf(l);
    if (!reached[static_cast<size_t>(v)]) {
      reached[static_cast<size_t>(v)] = 1;
      stack.push_back(v);
    }
  };
  for (int q : query)
    if (q >= 0) reach(gp.queries[static_cast<size_t>(q)].literal);
  for (const auto& e : gp.evidence) reach(e.literal);
  while (!stack.empty()) {
    const logic::GroundNode& node = gp.nodes[static_cast<size_t>(stack.back())];
    stack.pop_back();
    if (node.kind == logic::GroundNode::Kind::Fact) relevant[static_cast<size_t>(node.fact)] = 1;
    for (logic::Literal c : node.children) reach(c);
  }
  // every grounding of every decision, in the order read; its fact, -1 when no utility depends on it
  std::vector<std::string> names;
  std::vector<int> fact;
  for (int f : program.decisionFacts()) {
    names.push_back(gp.facts[static_cast<size_t>(f)].name);
    fact.push_back(relevant[static_cast<size_t>(f)] ? f : -1);
  }
  backend.prepare(gp);
  size_t evaluations = 0;
  auto expectedUtility = [&](const std::vector<char>& choice) {
    std::vector<logic::ProbabilityUpdate> updates;
    for (size_t d = 0; d < names.size(); ++d)
      if (fact[d] >= 0) updates.push_back({fact[d], choice[d] ? 1.0 : 0.0});
    backend.setProbabilities(updates);
    ++evaluations;
    InferenceResult r;
    try {
      r = backend.marginals({}, true);
    } catch (const ImpossibleEvidence&) {
      return -std::numeric_limits<double>::infinity();  // the evidence rules this choice out
    }
    double eu = 0;
    for (size_t u = 0; u < utilities.size(); ++u)
      if (query[u] >= 0) eu += utilities[u].value * r.marginals[static_cast<size_t>(query[u])].probability;
    // each utility is finite; their sum need not be (1e308 twice): refused,
    // not printed as SCORE: inf or taken for impossible evidence (nan)
    if (!std::isfinite(eu))
      throw ModelError(po.file + ": --dt: the expected utility of an assignment is " +
                       (std::isnan(eu) ? "nan" : "inf") +
                       ": the utilities sum past the double range (about 1.8e308); scale them down");
    return eu;
  };
  std::vector<char> best(names.size(), 0);
  double bestScore = -std::numeric_limits<double>::infinity();
  constexpr size_t kMostExhaustive = 30;  // 2^30 evaluations: hours even at a microsecond each
  const bool exhaustive = po.search == "exhaustive" || (po.search == "auto" && names.size() <= kExhaustiveDecisions);
  if (exhaustive && names.size() > kMostExhaustive)
    throw InputError(po.file + ": --dt --search exhaustive: " + std::to_string(names.size()) + " decisions are 2^" +
                     std::to_string(names.size()) + " assignments, more than 2^" + std::to_string(kMostExhaustive) +
                     "; use --search local");
  if (exhaustive) {
    std::vector<char> choice(names.size(), 0);
    for (uint64_t mask = 0; mask < (uint64_t{1} << names.size()); ++mask) {
      for (size_t d = 0; d < names.size(); ++d) choice[d] = (mask >> d) & 1u;
      const double eu = expectedUtility(choice);
      if (eu > bestScore) {
        bestScore = eu;
        best = choice;
      }
    }
  } else {
    bestScore = expectedUtility(best);
    for (bool improved = true; improved;) {
      improved = false;
      for (size_t d = 0; d < names.size(); ++d) {
        best[d] ^= 1;
        const double eu = expectedUtility(best);
        if (eu > bestScore + 1e-12) {
          bestScore = eu;
          improved = true;
        } else {
          best[d] ^= 1;
        }
      }
    }
    if (po.search == "auto")
      std::cerr << "dt: " << names.size() << " decisions, more than " << kExhaustiveDecisions
                << " for trying every assignment: a local optimum by flipping one decision at a time (" << evaluations
                << " evaluations)\n";
  }
  if (!(bestScore > -std::numeric_limits<double>::infinity()))
    throw ModelError("--dt: the evidence has probability 0 whatever the decisions");
  if (po.json) {
    nlohmann::json j;
    j["file"] = po.file;
    j["task"] = "dt";
    j["search"] = exhaustive ? "exhaustive" : "local";
    j["evaluations"] = evaluations;
    j["score"] = bestScore;
    nlohmann::json decisions = nlohmann::json::array();
    for (size_t d = 0; d < names.size(); ++d)
      decisions.push_back({{"decision", names[d]}, {"value", best[d] != 0}, {"relevant", fact[d] >= 0}});
    j["decisions"] = decisions;
    printJson(j);
    return;
  }
  for (size_t d = 0; d < names.size(); ++d) std::cout << names[d] << ":\t" << (best[d] ? 1 : 0) << "\n";
  std::cout << "SCORE: " << formatProbability(bestScore) << "\n";
}

// The run config's inference plugin ([inference] name, --backend first),
// loaded and configured: `taskDefaults` (a task's own defaults, for the
// parameters the plugin declares), then its [inference] values, --samples.
struct ConfiguredBackend {
  std::shared_ptr<InferenceBackend> backend;
  std::string name;
  bool exact = false;
};

ConfiguredBackend configuredBackend(const ProbOptions& po, const GlobalOptions& options,
                                    const std::vector<std::pair<std::string, ParamValue>>& taskDefaults = {}) {
  PluginChoices flags;
  flags.inference = po.backend;
  flags.inferenceFlag = "--backend";
  const RunConfig config = runConfigFor(options.configFile, options.overrides, flags);
  auto backend = loadInferenceBackend(config.inference.name);
  ParamSet params(backend->parameters());
  for (const auto& [key, value] : taskDefaults)
    for (const ParamSpec& spec : backend->parameters()) {
      ParamValue v = value;
      if (spec.name == key && !checkParam(spec, v)) params.set(key, v);
    }
  for (const auto& [key, value] : config.inference.values.values()) params.set(key, value);
  if (po.samples) {
    bool declared = false;
    for (const ParamSpec& spec : backend->parameters()) {
      if (spec.name != "samples") continue;
      declared = true;
      ParamValue v = *po.samples;
      if (auto err = checkParam(spec, v)) throw InputError("--samples: " + *err);
      params.set("samples", v);
    }
    if (!declared)
      throw InputError("--samples: the backend '" + config.inference.name + "' takes no samples parameter");
  }
  backend->configure(params);
  const bool exact = backend->capabilities().exact;
  return {std::move(backend), config.inference.name, exact};
}

// `--stats`: what the backend says it did (the optional InferenceStatistics;
// the guard answers nothing for a plugin without it), one line on stderr
void printInferenceStats(const std::string& name, const InferenceBackend& backend) {
  const auto* stats = dynamic_cast<const InferenceStatistics*>(&backend);
  if (!stats) return;
  const auto pairs = stats->statistics();
  if (pairs.empty()) return;
  std::cerr << name << ":";
  for (size_t i = 0; i < pairs.size(); ++i) std::cerr << (i ? ", " : " ") << pairs[i].first << " " << pairs[i].second;
  std::cerr << "\n";
}

// `--stats`: the last grounding's statistics on stderr (and the ground program's size)
void printGroundingStats(const logic::Program& program, const logic::GroundProgram* gp) {
  const auto& s = program.stats();
  std::cerr << "grounding: " << s.seconds << " s, " << s.tables << " tables, " << s.answers << " answers, "
            << s.derivations << " derivations, " << s.cyclicComponents << " cycles broken";
  if (gp) std::cerr << "; ground program: " << gp->nodes.size() << " nodes, " << gp->facts.size() << " facts";
  std::cerr << "\n";
}

// "1 example", "3 examples"
std::string counted(size_t n, const std::string& noun) { return std::to_string(n) + " " + noun + (n == 1 ? "" : "s"); }

// `problog lfi`: the t(...) parameters learnt from the examples, each as
// `annotation:\tvalue`, then the log-likelihood; -O writes the model with them
void printLearned(const ProbOptions& po, const GlobalOptions& options, logic::Program& program,
                  const logic::GroundingOptions& grounding, InferenceBackend& backend, bool exact) {
  DiagnosticSink sink;
  const std::vector<logic::Example> examples = logic::readExamples(po.lfi, sink);
  sink.throwIfErrors();
  if (examples.empty()) throw InputError(po.lfi + ": no examples (evidence facts, examples separated by ---)");
  if (!po.outputModel.empty()) refuseOverwritingInput(po.outputModel, {po.file, po.lfi}, "-O");
  logic::LearningOptions lo;
  lo.maxIterations = static_cast<size_t>(po.lfiIterations);
  lo.minImprovement = po.lfiDelta;
  lo.seed = options.seed;
  lo.grounding = grounding;
  if (!exact) {
    announceSeed(options);
    backend.setSeed(options.seed);
    std::cerr << "lfi: the backend estimates by sampling: the log-likelihood is noisy, so EM may run to "
                 "--lfi-iterations\n";
  }
  const logic::LearningResult r = logic::learnParameters(program, examples, backend, lo);
  const std::vector<logic::Program::Parameter> params = program.learnableParameters();
  if (!po.outputModel.empty()) writeFileAtomically(po.outputModel, [&](std::ostream& out) { out << r.model; });
  if (!r.converged)
    std::cerr << "lfi: stopped after " << counted(r.iterations, "iteration")
              << " (--lfi-iterations), while an iteration still gained more than " << po.lfiDelta
              << " in log-likelihood (--lfi-delta)\n";
  if (po.json) {
    nlohmann::json j;
    j["file"] = po.file;
    j["task"] = "lfi";
    j["examples"] = r.examples;
    j["iterations"] = r.iterations;
    j["converged"] = r.converged;
    j["log_likelihood"] = r.logLikelihood;
    j["facts"] = r.facts;
    j["seed"] = options.seed;
    nlohmann::json weights = nlohmann::json::array();
    for (size_t i = 0; i < params.size(); ++i)
      weights.push_back({{"parameter", params[i].annotation},
                         {"value", r.values[i]},
                         {"initial", r.initial[i]},
                         {"line", params[i].location.line},
                         {"column", params[i].location.column}});
    j["weights"] = weights;
    printJson(j);
    return;
  }
  // a parameter written like another is told apart by its line
  std::map<std::string, int> written;
  for (const auto& p : params) ++written[p.annotation];
  for (size_t i = 0; i < params.size(); ++i) {
    std::cout << params[i].annotation;
    if (written[params[i].annotation] > 1) std::cout << " (line " << params[i].location.line << ")";
    std::cout << ":\t" << formatProbability(r.values[i]) << "\n";
  }
  std::cout << "% log-likelihood: " << formatProbability(r.logLikelihood) << " (" << counted(r.examples, "example")
            << ", " << counted(r.iterations, "iteration") << ")\n";
}

void runProb(const ProbOptions& po, const GlobalOptions& options) {
  logic::Program program;
  DiagnosticSink sink;
  bool ok = program.loadFile(po.file, sink);
  if (!ok) sink.throwIfErrors();  // the program's main prints the rendered errors
  if (!sink.diagnostics().empty()) sink.render(std::cerr);  // warnings
  if (po.exportProblog) {
    std::cout << program.toProblog();
    return;
  }
  logic::GroundingOptions grounding;
  grounding.maxAnswers = po.maxAnswers;
  std::vector<logic::Program::Utility> utilities;
  if (po.dt) {
    grounding.decisions = true;
    if (program.decisions().empty())
      throw InputError(po.file + ": --dt: the program has no decisions (?::a. or ?::a(X) :- body(X).)");
    utilities = decisionUtilities(po, program, grounding);
    if (utilities.empty()) throw InputError(po.file + ": --dt: the program has no utility(Atom, Value) facts or rules");
    for (const auto& u : utilities) program.addQuery(u.source);  // what the expected utility needs
    // every grounding of every decision, those no utility depends on too
    for (const auto& d : program.decisionGoals()) program.addQuery(d);
  }
  if (!po.lfi.empty()) {
    // EM asks for every learnable fact's marginal under every example: the
    // exact backend's d-DNNF gives them all from one downward pass over one
    // circuit per example, where the OBDD conjoins each fact with each
    // example (a 40-step HMM, 60 examples, 50 iterations: 0.5 s and 14 MB
    // against 7.9 s and 434 MB), so its race tries the d-DNNF first (where
    // the d-DNNF grows faster, as on smokers, it fails its first budget in
    // milliseconds and the OBDD goes on). The run config's choice still wins.
    const ConfiguredBackend configured = configuredBackend(po, options, {{"prefer", ParamValue(std::string("ddnnf"))}});
    printLearned(po, options, program, grounding, *configured.backend, configured.exact);
    if (po.stats) printGroundingStats(program, nullptr);
    return;
  }
  logic::GroundProgram gp = program.ground(grounding);
  auto printGroundingStats = [&] { cli::printGroundingStats(program, &gp); };
  if (po.printGround) {
    gp.print(std::cout);
    if (po.stats) printGroundingStats();
    return;
  }
  if (po.sampleWorlds) {
    printSamples(po, options, gp);
    if (po.stats) printGroundingStats();
    return;
  }
  const ConfiguredBackend configured = configuredBackend(po, options);
  const std::string& backendName = configured.name;
  const auto& backend = configured.backend;
  if (po.dt) {
    try {
      printDecisions(po, program, utilities, gp, *backend);
    } catch (const ImpossibleEvidence& e) {
      sayWhereTheEvidenceIs(program, e, "InconsistentEvidenceError");
    }
    if (po.stats) printGroundingStats();
    return;
  }
  if (po.mpe) {
    try {
      printExplanation(po, backendName, gp, *backend);
    } catch (const ImpossibleEvidence& e) {
      sayWhereTheEvidenceIs(program, e, "InconsistentEvidenceError");
    }
    if (po.stats) printGroundingStats();
    return;
  }
  const bool exact = configured.exact;
  if (!exact) {
    announceSeed(options);
    backend->setSeed(options.seed);
  }
  InferenceResult r;
  try {
    r = logic::evaluate(gp, *backend);
  } catch (const ImpossibleEvidence& e) {
    sayWhereTheEvidenceIs(program, e, "InconsistentEvidenceError");
  } catch (const PrecisionError& e) {
    sayWhereTheEvidenceIs(program, e, "PrecisionError");
  }
  if (po.json) {
    nlohmann::json j;
    j["file"] = po.file;
    j["backend"] = backendName;
    j["exact"] = exact;
    nlohmann::json queries = nlohmann::json::array();
    for (const Marginal& m : r.marginals)
      queries.push_back({{"query", m.query},
                         {"probability", m.probability},
                         {"standard_error", exact ? nlohmann::json(nullptr) : nlohmann::json(m.standardError)}});
    j["queries"] = queries;
    if (!exact) {
      j["effective_sample_size"] = r.samples;
      j["evidence_probability"] = r.evidenceProbability;
      j["log_evidence_probability"] = r.logEvidence();  // finite where P(e) reads 0
      j["seed"] = options.seed;
    }
    printJson(j);
  } else {
    // ProbLog2's lines, whatever the backend, so that scripts reading
    // `query:\tprobability` keep working (a sampling run's standard errors
    // are in --json; their largest is said on stderr)
    double largestError = 0;
    for (const Marginal& m : r.marginals) {
      std::cout << m.query << ":\t" << formatProbability(m.probability) << "\n";
      largestError = std::max(largestError, m.standardError);
    }
    if (!exact && !r.marginals.empty())
      std::cerr << "sampling: standard errors up to " << largestError << " (each query's: --json)\n";
  }
  if (po.stats) {
    printGroundingStats();
    if (!exact)
      std::cerr << "sampling: effective sample size " << r.samples << ", P(evidence) " << r.evidenceProbability
                << " (ln " << r.logEvidence() << ")\n";
    printInferenceStats(backendName, *backend);
  }
}

}  // namespace

void registerLogicCommands(CLI::App& app, GlobalOptions& options) {
  auto po = std::make_shared<ProbOptions>();
  CLI::App* cmd = app.add_subcommand("prob", "ground a ProbLog program and print the probability of each query");
  cmd->add_option("file", po->file, "the ProbLog program (.pl)")->required()->check(inputFile());
  cmd->add_option("--backend", po->backend,
                  "inference plugin: exact or sampling (default: the run config's, exact; its parameters: --set "
                  "inference.KEY=V)");
  CLI::Option* samples = cmd->add_option("--samples", po->samples, "samples per query (sampling backend)");
  CLI::Option* ground =
      cmd->add_flag("--ground", po->printGround, "print the relevant ground program instead of evaluating it");
  CLI::Option* exportText =
      cmd->add_flag("--export", po->exportProblog, "print the program as ProbLog text (as read) and stop");
  CLI::Option* mpe = cmd->add_flag(
      "--mpe", po->mpe,
      "print the most probable explanation, as `problog mpe`: the most probable world where the evidence holds (each "
      "query true or \\+query, every fact's value without queries) and its probability (exact backend)");
  CLI::Option* sample =
      cmd->add_option("--sample", po->sampleWorlds,
                      "draw N possible worlds, as `problog sample`: the true queries of each, then ----; evidence by "
                      "rejection (seeded by --seed)")
          ->check(CLI::Range(int64_t{1}, int64_t{100000000}));
  CLI::Option* dt = cmd->add_flag(
      "--dt", po->dt,
      "DTProbLog, as `problog dt`: the values of the decisions (?::a. or ?::a(X) :- body(X).) of highest expected "
      "utility, the sum of V * P(A | evidence) over utility(A, V) facts and rules, then SCORE (--search: every "
      "assignment up to 16 decisions, a local search above)");
  CLI::Option* lfi =
      cmd->add_option("--lfi", po->lfi,
                      "learn the program's t(_)::... probabilities from the examples in this file, as `problog lfi` "
                      "(evidence facts, examples separated by lines starting with ---): EM, then each parameter's "
                      "value and the log-likelihood")
          ->check(inputFile());
  cmd->add_option("--lfi-iterations", po->lfiIterations, "--lfi: at most this many EM iterations (ProbLog2's -n)")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, int64_t{1000000000}))
      ->needs(lfi);
  cmd->add_option("--lfi-delta", po->lfiDelta,
                  "--lfi: stop when an iteration gains less log-likelihood than this (ProbLog2's -d)")
      ->capture_default_str()
      ->check(finiteNonNegative())
      ->needs(lfi);
  cmd->add_option("-O,--output-model", po->outputModel, "--lfi: write the model with the learnt values to this file")
      ->needs(lfi);
  cmd->add_option("--search", po->search,
                  "--dt: exhaustive (every assignment, at most 30 decisions), local (flip one decision at a time "
                  "from all false while that gains), or auto: exhaustive up to 16 decisions, local above "
                  "(ProbLog2's -s)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "exhaustive", "local"}))
      ->needs(dt);
  for (CLI::Option* a : {ground, exportText, mpe, sample, dt, lfi})
    for (CLI::Option* b : {ground, exportText, mpe, sample, dt, lfi})
      if (a != b) a->excludes(b);
  samples->excludes(mpe);
  samples->excludes(sample);
  cmd->add_flag("--stats", po->stats, "print grounding statistics to stderr");
  cmd->add_flag("--json", po->json,
                "print one JSON object: each query's probability (and standard error with sampling), the backend, "
                "the effective sample size");
  cmd->add_option("--max-answers", po->maxAnswers,
                  "stop grounding with an error after this many derived atoms (guards programs with infinitely many)")
      ->check(wholeNumber(1))
      ->capture_default_str();
  cmd->callback([po, &options]() { runProb(*po, options); });
}

}  // namespace semap::cli
