#pragma once
/// @file Estimating a policy's value by simulation: N seeded runs from the
/// initial belief, parallel over runs, mean with a 95% confidence interval.

#include <cstdint>
#include <string>
#include <vector>

#include "semap/pomdp/model.hpp"
#include "semap/pomdp/policy.hpp"

namespace semap::pomdp {

/// How a run is scored.
enum class Scoring {
  /// sum_t gamma^t r_t over the whole horizon (what the solvers' bounds estimate).
  Discounted,
  /// The same sum, but a run ends on arrival in a goal state (goalStates: one
  /// that every action sends back to the start distribution, as hallway's and
  /// hallway2's goals), the arrival's step included: the protocol of the
  /// Perseus/PBVI papers. A model without such states is refused.
  Episodic
};
/// "discounted" or "episodic".
std::string toString(Scoring scoring);
/// Parses the above; throws InputError otherwise.
Scoring parseScoring(const std::string& text);

/// Options of evaluatePolicy.
struct EvaluateOptions {
  int runs = 1000;        ///< number of simulated runs
  int horizon = 0;        ///< steps per run; 0 = enough that the discounted tail is below 0.01
  Scoring scoring = Scoring::Discounted;
  uint64_t seed = 0;      ///< root seed; run i uses Seeder(seed).stream("evaluate", i)
  bool lookahead = false; ///< act by one step of lookahead on the vectors instead of the best vector's action
};

/// What evaluatePolicy measured.
struct EvaluateResult {
  double mean = 0;          ///< mean (discounted) return over the runs
  double ci95 = 0;          ///< t(0.975, runs - 1) * sd / sqrt(runs); NaN with one run (no interval)
  double stddev = 0;        ///< sample standard deviation of the returns
  int runs = 0;
  int horizon = 0;          ///< the horizon used
  Scoring scoring = Scoring::Discounted;
  double meanSteps = 0;     ///< mean number of steps a run took (episodic runs may stop early)
  std::vector<double> returns;  ///< per run, in run order
};

/// The most steps defaultHorizon gives.
constexpr int kMaxDefaultHorizon = 100000;

/// The horizon at which the discounted tail max|R| gamma^H / (1 - gamma)
/// drops below `epsilon` and below 1e-4 of max|R| / (1 - gamma) (so that
/// the horizon does not depend on the rewards' scale), at most
/// kMaxDefaultHorizon (a discount of 0.99999999 would need 2.5e9 steps;
/// before the cap it overflowed to 1).
int defaultHorizon(const Model& model, double epsilon = 0.01);

/// max|R| gamma^H / (1 - gamma): what a run of H steps may leave out.
double discountedTail(const Model& model, int horizon);

/// Goal states: those from which every action goes back to the initial belief
/// (within 0.01 in L1) and not to themselves, as the goals of hallway and
/// hallway2, whose reward is earned on arrival. One flag per state.
std::vector<char> goalStates(const Model& model);

/// The two-sided 95% quantile of Student's t with `df` degrees of freedom
/// (12.71 at 1, 2.04 at 30, 1.96 in the limit).
double studentT975(int df);

/// Simulates the policy: the true state starts from a draw of the initial
/// belief; each step takes the action of the best alpha vector at the belief
/// (with options.lookahead, the action maximising R(b,a) + gamma sum_o
/// p(o|b,a) V(b_ao) on the vectors' V instead: slower by |A||O|, and a check
/// of how far the vectors are from their own Bellman backup),
/// adds R(s,a) plus, per IR factor, the reward of the choice that is best at
/// the current belief (bestInformationReward) in the true state, samples s'
/// and o, and updates the belief. Runs are parallel (parallel::forEach) and
/// each has its own seed, so the result does not depend on --threads.
EvaluateResult evaluatePolicy(const Model& model, const Policy& policy, const EvaluateOptions& options = {});

}  // namespace semap::pomdp
