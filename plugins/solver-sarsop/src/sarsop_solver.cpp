// The "sarsop" solver plugin: parameters, capabilities and the solve entry
// point around SarsopEngine.

#include "sarsop_engine.hpp"
#include "semap/core/error.hpp"
#include "semap/plugin/descriptor.hpp"
#include "semap/plugin/solver.hpp"

namespace semap::sarsop {

class SarsopSolver : public Solver {
 public:
  SarsopSolver() { configure(ParamSet(parameters())); }

  PluginInfo info() const override {
    return {"sarsop", Category::Solver, "1.0",
            "SARSOP (Kurniawati, Hsu & Lee 2008): point-based POMDP solver with lower and upper bounds"};
  }

  Capabilities capabilities() const override {
    Capabilities c;
    c.anytime = true;
    c.upperBound = true;
    c.informationRewards = true;
    c.deterministic = true;
    c.parallel = true;
    return c;
  }

  std::vector<ParamSpec> parameters() const override {
    return {
        ParamSpec::real("kappa", 0.5, 1e-6, 0.99,
                        "trial improvement factor: each trial aims to cut the gap at the root by this fraction"),
        ParamSpec::real("delta", 0.1, 0.0, 2.0,
                        "delta-dominance: a vector best at no tree belief is kept if it may win within this L1 "
                        "distance of the belief it was backed up at (0 keeps only vectors best somewhere)"),
        ParamSpec::real("prune_growth", 0.1, 0.0, 100.0,
                        "prune the lower bound when the number of alpha vectors grew by this fraction"),
        ParamSpec::integer("sds_bins", 5, 0, 1000,
                           "selective deep sampling: bins per dimension (upper-bound value, entropy); 0 = off"),
        ParamSpec::real("fib_tolerance", 1e-7, 1e-14, 1.0,
                        "the fast informed bound iterates until no Q(s,a) changes by more"),
        ParamSpec::real("fib_time_fraction", 0.2, 0.0, 1.0,
                        "share of the time limit the fast informed bound may take at most"),
        ParamSpec::integer("max_depth", 0, 0, 1000000, "trial depth limit; 0 = automatic (from the discount)"),
        ParamSpec::real("progress_interval", 0.5, 0.0, std::nullopt, "seconds between progress reports"),
        ParamSpec::boolean("parallel", true,
                           "expand beliefs and refresh bounds through the kernel's thread arena (same result "
                           "as serial; only large beliefs are worth it)"),
    };
  }

  void configure(const ParamSet& params) override {
    Plugin::configure(params);
    SarsopOptions o;
    o.kappa = params.getReal("kappa");
    o.delta = params.getReal("delta");
    o.pruneGrowth = params.getReal("prune_growth");
    o.sdsBins = static_cast<int>(params.getInt("sds_bins"));
    o.fibTolerance = params.getReal("fib_tolerance");
    o.fibTimeFraction = params.getReal("fib_time_fraction");
    o.maxDepth = static_cast<int>(params.getInt("max_depth"));
    o.progressInterval = params.getReal("progress_interval");
    o.parallel = params.getBool("parallel");
    options_ = o;
  }

  SolveResult solve(const pomdp::Model& model, const pomdp::Vector& initialBelief,
                    const pomdp::Termination& termination, uint64_t /*seed: SARSOP draws nothing*/,
                    const ProgressCallback& progress) override {
    // the target gap at b0 is the termination's precision (--precision,
    // [solver] precision), as for every solver
    const pomdp::Termination& t = termination;
    const pomdp::TerminationWatch watch(t);
    try {
      SarsopEngine engine(model, options_, [&] { return watch.interrupted(); });
      // the engine's clock starts now: what the tables took comes off its limit
      pomdp::Termination rest = t;
      rest.timeLimitSeconds = t.timeLimitSeconds - watch.seconds();
      SolveResult result = engine.solve(initialBelief, rest, progress);
      result.seconds = watch.seconds();
      return result;
    } catch (const Interrupted&) {
      return stoppedDuringSetUp(model, initialBelief, watch.interruption(), watch.seconds(),
                                "building the backup tables");
    }
  }

 private:
  SarsopOptions options_;
};

}  // namespace semap::sarsop

SEMAP_EXPORT_PLUGIN(semap::sarsop::SarsopSolver, "sarsop", "solver", "1.0",
                    "SARSOP (Kurniawati, Hsu & Lee 2008): point-based POMDP solver with lower and upper bounds");
