// The kernel side of the plugin boundary: one wrapper per category that
// forwards every virtual call inside try/catch and checks the results
// against the interface's contract.
#include <boost/core/demangle.hpp>
#include <cmath>
#include <iomanip>
#include <limits>
#include <new>
#include <set>
#include <sstream>

#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/core/log.hpp"
#include "semap/plugin/loader.hpp"

namespace semap {

ParamSet completeParams(const std::string& plugin, const std::vector<ParamSpec>& specs, const ParamSet& given) {
  std::vector<std::string> names;
  for (const auto& s : specs) names.push_back(s.name);
  ParamSet out(specs);
  for (const auto& [key, value] : given.values()) {
    auto it = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.name == key; });
    if (it == specs.end()) {
      std::string hint = didYouMean(key, names);
      throw InputError("plugin '" + plugin + "' has no parameter '" + key + "'" + (hint.empty() ? "" : "; " + hint));
    }
    ParamValue v = value;
    if (auto err = checkParam(*it, v)) throw InputError("plugin '" + plugin + "': " + *err);
    out.set(key, std::move(v));
  }
  return out;
}

namespace {

/// A bound in a message: enough digits that two that differ by the guard's
/// tolerance print differently.
std::string formatBound(double v) {
  std::ostringstream out;
  out << std::setprecision(10) << v;
  return out.str();
}

/// `message` starting with "plugin '<plugin>': " (unless it already does).
std::string naming(const std::string& plugin, const std::string& message) {
  const std::string prefix = "plugin '" + plugin + "': ";
  return message.compare(0, prefix.size(), prefix) == 0 ? message : prefix + message;
}

/// Runs f(). Whoever raised it inside the call, the plugin or a kernel helper
/// it called, an error is the plugin's fault unless it is about the user's
/// input: an InputError (bad input, naming its file) and a ModelError (a
/// model or program this plugin cannot handle: too large, P(e) = 0; or its
/// PrecisionError refinement: an estimate less precise than asked) come back
/// as kernel-built copies of the same type (so nothing in flight refers to the
/// plugin's code; exit code 1), a ModelError with the plugin's name in front.
/// Anything else becomes a PluginError naming the plugin and the call (exit
/// code 3): a plain semap::Error too, which is what kernel types and helpers
/// throw when they are misused (a ParamSet read of an undeclared name,
/// Policy::value on a vector of the wrong size), a bug of the plugin.
template <typename F>
auto guarded(const std::string& plugin, const char* call, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const PluginError& e) {
    throw PluginError::withMessage(e.plugin(), e.what());
  } catch (const InputError& e) {
    // a refusal of the plugin's own settings, or of the world it partitions,
    // names no file: the plugin's name says whose it is
    const std::string c = call, what = e.what();
    const bool named = what.compare(0, plugin.size() + 2, plugin + ": ") == 0;  // "cluster: max_states = 3 ..."
    throw InputError((c == "configure()" || c == "partition()") && !named ? naming(plugin, what) : what);
  } catch (const PrecisionError& e) {
    throw PrecisionError(naming(plugin, e.what()));
  } catch (const ImpossibleEvidence& e) {
    throw ImpossibleEvidence(naming(plugin, e.what()));
  } catch (const ModelError& e) {
    throw ModelError(naming(plugin, e.what()));
  } catch (const Interrupted& e) {
    throw PluginError(plugin, std::string(call) + " let semap::Interrupted escape (" + e.what() +
                                  "): catch it where the limit stops the work and return the best result so far (a "
                                  "solver stopped in its set-up: semap::stoppedDuringSetUp)");
  } catch (const Error& e) {
    throw PluginError(plugin, std::string(call) + " threw semap::Error: " + e.what());
  } catch (const std::bad_alloc&) {
    // the machine's limit, not the plugin's bug: a model or program too large
    throw ModelError(naming(
        plugin, std::string(call) + " ran out of memory (std::bad_alloc): the input is too " +
                    "large for this machine's memory" +
                    (std::string(call) == "solve()" ? "; --memory MB (or [solver] memory) stops a solve with its best "
                                                      "policy before the memory runs out"
                                                    : std::string())));
  } catch (const std::exception& e) {
    throw PluginError(plugin, std::string(call) + " threw " + boost::core::demangle(typeid(e).name()) + ": " +
                                  e.what());
  } catch (...) {
    throw PluginError(plugin, std::string(call) + " threw an exception that is not a std::exception");
  }
}

/// The common part: info, capabilities, parameters, configure.
template <typename Interface>
class GuardedBase : public Interface {
 public:
  explicit GuardedBase(std::shared_ptr<Interface> inner) : inner_(std::move(inner)) {
    if (!inner_) throw Error("guard(): no plugin instance");
    info_ = guarded("?", "info()", [&] { return inner_->info(); });
    name_ = info_.name;
    specs_ = guarded(name_, "parameters()", [&] { return inner_->parameters(); });
    capabilities_ = guarded(name_, "capabilities()", [&] { return inner_->capabilities(); });
    this->params_ = ParamSet(specs_);
  }
  PluginInfo info() const override { return info_; }
  Capabilities capabilities() const override { return capabilities_; }
  std::vector<ParamSpec> parameters() const override { return specs_; }
  void configure(const ParamSet& params) override {
    ParamSet complete = completeParams(name_, specs_, params);
    guarded(name_, "configure()", [&] { inner_->configure(complete); });
    this->params_ = complete;
    configured_ = true;
  }

 protected:
  /// Before the first real call: a plugin nobody configured gets its defaults.
  void ensureConfigured() {
    if (!configured_) configure(ParamSet());
  }
  bool configured_ = false;
  std::shared_ptr<Interface> inner_;
  PluginInfo info_;
  std::string name_;
  std::vector<ParamSpec> specs_;
  Capabilities capabilities_;
};

class GuardedSolver final : public GuardedBase<Solver> {
 public:
  using GuardedBase::GuardedBase;
  SolveResult solve(const pomdp::Model& model, const pomdp::Vector& initialBelief,
                    const pomdp::Termination& termination, uint64_t seed,
                    const ProgressCallback& progress) override {
    ensureConfigured();
    // the caller's mistake, not the plugin's: refused before the plugin runs
    if (initialBelief.size() != model.numStates())
      throw Error("solve(): the initial belief has " + std::to_string(initialBelief.size()) + " entries for " +
                  std::to_string(model.numStates()) + " states");
    if (model.hasInformationRewards() && !capabilities_.informationRewards)
      return solveFlattened(model, initialBelief, termination, seed, progress);
    return solveChecked(model, initialBelief, termination, seed, progress);
  }

 private:
  /// A solver that does not declare informationRewards would read only
  /// `reward` and ignore the IR factors: it gets the equivalent flat model
  /// whose actions are the joint (domain action x IR choices), and its
  /// policy's joint actions are split back into domain action + IR choices.
  SolveResult solveFlattened(const pomdp::Model& model, const pomdp::Vector& initialBelief,
                             const pomdp::Termination& termination, uint64_t seed, const ProgressCallback& progress) {
    pomdp::Model flat;
    try {
      flat = pomdp::flattenInformationRewards(model);
    } catch (const ModelError& e) {
      throw PluginError(name_,
                        "does not declare the informationRewards capability, and the model's "
                        "information rewards cannot be flattened for it (" +
                            std::string(e.what()) +
                            "); use a solver that declares informationRewards (semap plugins lists them)");
    }
    log::info(
        "solver plugin '{}' does not declare informationRewards: solving the flattened model '{}' ({} joint actions)",
        name_, model.name, flat.numActions());
    SolveResult r = solveChecked(flat, initialBelief, termination, seed, progress);
    if (r.status == pomdp::SolveStatus::Failed) return r;
    for (auto& alpha : r.policy.vectors) {
      pomdp::FlattenedAction split = pomdp::splitFlattenedAction(model, alpha.action);
      alpha.action = split.action;
      alpha.irChoices = std::move(split.irChoices);
    }
    return r;
  }

  /// The plugin's solve of `model`, its result checked against the contract.
  SolveResult solveChecked(const pomdp::Model& model, const pomdp::Vector& initialBelief,
                           const pomdp::Termination& termination, uint64_t seed, const ProgressCallback& progress) {
    SolveResult r = guarded(name_, "solve()", [&] { return inner_->solve(model, initialBelief, termination, seed, progress); });
    if (r.status == pomdp::SolveStatus::Failed) return r;
    auto bad = [&](const std::string& why) { return PluginError(name_, "solve() returned " + why); };
    if (r.policy.empty()) throw bad("an empty policy without reporting failure");
    for (size_t i = 0; i < r.policy.vectors.size(); ++i) {
      const auto& a = r.policy.vectors[i];
      if (a.values.size() != model.numStates())
        throw bad("alpha vector " + std::to_string(i) + " of size " + std::to_string(a.values.size()) + " for " +
                  std::to_string(model.numStates()) + " states");
      if (a.action < 0 || a.action >= model.numActions())
        throw bad("alpha vector " + std::to_string(i) + " with action " + std::to_string(a.action) + " of " +
                  std::to_string(model.numActions()));
      if (!a.values.allFinite()) throw bad("alpha vector " + std::to_string(i) + " with a non-finite value");
    }
    if (r.policy.numStates == 0) r.policy.numStates = model.numStates();
    if (r.policy.numStates != model.numStates())
      throw bad("a policy with numStates = " + std::to_string(r.policy.numStates) + " for " +
                std::to_string(model.numStates()) + " states");
    if (!std::isfinite(r.lowerBound)) throw bad("a non-finite lower bound");
    // The bounds are what `semap solve`, run manifests and the coordinator's
    // partition values report: the lower one must be the policy's own value.
    // Both sides are sums of the same doubles, so only rounding may separate
    // them; 1e-6 relative is far above that and far below any real error.
    const double value = r.policy.value(initialBelief);
    auto tolerance = [](double v) { return 1e-6 * (1 + std::abs(v)); };
    if (std::abs(r.lowerBound - value) > tolerance(value))
      throw bad("lower bound " + formatBound(r.lowerBound) + ", but its policy's value at the initial belief is " +
                formatBound(value) + " (lowerBound must be policy.value(initialBelief))");
    if (r.upperBound) {
      if (!capabilities_.upperBound)
        throw bad("an upper bound (" + formatBound(*r.upperBound) + ") but does not declare the upperBound capability");
      if (!std::isfinite(*r.upperBound)) throw bad("a non-finite upper bound");
      if (*r.upperBound < r.lowerBound - tolerance(r.lowerBound))
        throw bad("upper bound " + formatBound(*r.upperBound) + " below its lower bound " + formatBound(r.lowerBound));
    }
    return r;
  }
};

class GuardedInference final : public GuardedBase<InferenceBackend>,
                               public ExplanationBackend,
                               public InferenceStatistics {
 public:
  using GuardedBase::GuardedBase;
  void prepare(const logic::GroundProgram& program) override {
    ensureConfigured();
    guarded(name_, "prepare()", [&] { inner_->prepare(program); });
    queries_ = program.queries.size();
    facts_ = program.facts.size();
    programEvidence_ = program.evidence.size();
    prepared_ = true;
  }
  InferenceResult marginals(const std::vector<logic::EvidenceItem>& evidence, bool useProgramEvidence) override {
    if (!prepared_) throw PluginError(name_, "marginals() called before prepare()");
    // A backend without the capability would answer P(q), not P(q | e).
    const size_t conditions = !evidence.empty() ? evidence.size() : useProgramEvidence ? programEvidence_ : 0;
    if (conditions > 0 && !capabilities_.evidence)
      throw PluginError(name_, "does not declare the evidence capability, and this call conditions on " +
                                   std::to_string(conditions) +
                                   (evidence.empty() ? " evidence/2 literal(s) of the program"
                                                     : " evidence literal(s) (e.g. the camera's answers)") +
                                   "; use a backend that declares evidence (semap plugins lists them)");
    InferenceResult r = guarded(name_, "marginals()", [&] { return inner_->marginals(evidence, useProgramEvidence); });
    if (r.marginals.size() != queries_)
      throw PluginError(name_, "marginals() returned " + std::to_string(r.marginals.size()) + " answers for " +
                                   std::to_string(queries_) + " queries");
    for (auto& m : r.marginals) {
      if (!std::isfinite(m.probability) || m.probability < -1e-9 || m.probability > 1 + 1e-9)
        throw PluginError(name_, "marginals() returned P(" + m.query + ") = " + std::to_string(m.probability));
      m.probability = std::clamp(m.probability, 0.0, 1.0);
    }
    checkEvidenceProbability(r);
    return r;
  }
  void setProbabilities(const std::vector<logic::ProbabilityUpdate>& updates) override {
    if (!prepared_) throw PluginError(name_, "setProbabilities() called before prepare()");
    for (const auto& u : updates)
      if (!std::isfinite(u.probability) || u.probability < 0 || u.probability > 1)
        throw ModelError("probability update of fact " + std::to_string(u.fact) + " to " +
                         std::to_string(u.probability) + " is not in [0, 1]");
    guarded(name_, "setProbabilities()", [&] { inner_->setProbabilities(updates); });
  }
  void setSeed(uint64_t seed) override {
    guarded(name_, "setSeed()", [&] { inner_->setSeed(seed); });
  }
  // the optional interface: forwarded when the plugin has it, refused as a
  // usage error when it has not
  Explanation mostProbableExplanation(const std::vector<logic::EvidenceItem>& evidence,
                                      bool useProgramEvidence) override {
    auto* inner = dynamic_cast<ExplanationBackend*>(inner_.get());
    if (!inner)
      throw InputError("the inference backend '" + name_ +
                       "' does not compute most probable explanations (the exact backend does)");
    if (!prepared_) throw PluginError(name_, "mostProbableExplanation() called before prepare()");
    Explanation e = guarded(name_, "mostProbableExplanation()",
                            [&] { return inner->mostProbableExplanation(evidence, useProgramEvidence); });
    if (e.facts.size() != facts_)
      throw PluginError(name_, "mostProbableExplanation() returned a world of " + std::to_string(e.facts.size()) +
                                   " facts for a program of " + std::to_string(facts_));
    if (std::isnan(e.logProbability) || e.logProbability > 1e-9)
      throw PluginError(name_, "mostProbableExplanation() returned ln P(world) = " + formatBound(e.logProbability));
    return e;
  }

  // the other optional interface: nothing to say when the plugin has it not
  std::vector<std::pair<std::string, std::string>> statistics() const override {
    auto* inner = dynamic_cast<const InferenceStatistics*>(inner_.get());
    if (!inner) return {};
    return guarded(name_, "statistics()", [&] { return inner->statistics(); });
  }

 private:
  // P(e) in [0, 1], ln P(e) <= 0 and, where P(e) is a normal double, the
  // same number; a backend that gives only P(e) gets its logarithm
  void checkEvidenceProbability(InferenceResult& r) const {
    const double p = r.evidenceProbability;
    if (!std::isfinite(p) || p < 0 || p > 1 + 1e-9)
      throw PluginError(name_, "marginals() returned P(evidence) = " + formatBound(p));
    if (std::isnan(r.logEvidenceProbability)) r.logEvidenceProbability = std::log(p);
    const double l = r.logEvidenceProbability;
    const bool agree = p < std::numeric_limits<double>::min() ? l < std::log(std::numeric_limits<double>::min()) + 1e-6
                                                              : std::abs(l - std::log(p)) <= 1e-9 * std::max(1.0, -l);
    if (std::isnan(l) || l > 1e-9 || !agree)
      throw PluginError(name_, "marginals() returned ln P(evidence) = " + formatBound(l) +
                                   " with P(evidence) = " + formatBound(p) + "; they must be the same number");
    r.evidenceProbability = std::min(p, 1.0);
  }

  size_t queries_ = 0;
  size_t facts_ = 0;
  size_t programEvidence_ = 0;
  bool prepared_ = false;
};

class GuardedPartitioner final : public GuardedBase<Partitioner> {
 public:
  using GuardedBase::GuardedBase;
  std::vector<world::Partition> partition(const world::WorldModel& world) override {
    ensureConfigured();
    auto parts = guarded(name_, "partition()", [&] { return inner_->partition(world); });
    const int n = static_cast<int>(world.placements.size());
    std::vector<int> owner(n, -1);
    auto placementName = [&](int q) { return "'" + world.placements[q].name + "'"; };
    std::set<std::string> names;
    for (size_t p = 0; p < parts.size(); ++p) {
      // names key solver seeds and cached policies, and become file names (compile --out)
      if (parts[p].name.empty() || parts[p].name.find('/') != std::string::npos)
        throw PluginError(name_, "partition() returned partition " + std::to_string(p) + " named '" + parts[p].name +
                                     "' (a partition's name must be non-empty, without '/')");
      if (!names.insert(parts[p].name).second)
        throw PluginError(name_, "partition() returned two partitions named '" + parts[p].name + "'");
      if (parts[p].placements.empty())
        throw PluginError(name_, "partition() returned the empty partition '" + parts[p].name + "'");
      for (int q : parts[p].placements) {
        if (q < 0 || q >= n)
          throw PluginError(name_, "partition() returned placement index " + std::to_string(q) + " of " +
                                       std::to_string(n) + " placements");
        if (owner[q] >= 0)
          throw PluginError(name_, "partition() put placement " + placementName(q) + " in both '" +
                                       parts[owner[q]].name + "' and '" + parts[p].name + "'");
        owner[q] = static_cast<int>(p);
      }
    }
    for (int q = 0; q < n; ++q)
      if (owner[q] < 0) throw PluginError(name_, "partition() left placement " + placementName(q) + " out of every partition");
    return parts;
  }
};

/// Already guarded: do not wrap twice.
template <typename G, typename I>
std::shared_ptr<I> wrap(std::shared_ptr<I> p) {
  if (!p) throw Error("guard(): no plugin instance");
  if (dynamic_cast<G*>(p.get())) return p;
  return std::make_shared<G>(std::move(p));
}

}  // namespace

std::shared_ptr<Solver> guard(std::shared_ptr<Solver> solver) { return wrap<GuardedSolver>(std::move(solver)); }
std::shared_ptr<InferenceBackend> guard(std::shared_ptr<InferenceBackend> backend) {
  return wrap<GuardedInference>(std::move(backend));
}
std::shared_ptr<Partitioner> guard(std::shared_ptr<Partitioner> partitioner) {
  return wrap<GuardedPartitioner>(std::move(partitioner));
}

}  // namespace semap
