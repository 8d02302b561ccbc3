#include "semap/pomdp/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "semap/core/seeder.hpp"
#include "semap/pomdp/belief.hpp"

namespace semap::pomdp {

std::string toString(Scoring scoring) { return scoring == Scoring::Episodic ? "episodic" : "discounted"; }

Scoring parseScoring(const std::string& text) {
  if (text == "discounted") return Scoring::Discounted;
  if (text == "episodic") return Scoring::Episodic;
  throw InputError("unknown scoring '" + text + "': expected 'discounted' or 'episodic'");
}

namespace {
double largestAbsoluteReward(const Model& model) {
  return std::max(std::abs(model.minReward()), std::abs(model.maxReward()));
}
}  // namespace

int defaultHorizon(const Model& model, double epsilon) {
  const double g = model.discount;
  if (g <= 0) return 1;
  const double maxAbs = largestAbsoluteReward(model);
  if (!(maxAbs > 0)) return 1;  // no reward anywhere: every horizon scores 0
  // at most epsilon, and at most 1e-4 of the largest value: rewards of 1e-10
  // are scored over as many steps as rewards of 1 (they got 1 step, audit P)
  const double tail = std::min(epsilon, 1e-4 * maxAbs / (1 - g));
  const double h = std::log(tail * (1 - g) / maxAbs) / std::log(g);
  // clamped as a double: past INT_MAX the cast was undefined (it gave 1)
  return static_cast<int>(std::clamp(std::ceil(h), 1.0, static_cast<double>(kMaxDefaultHorizon)));
}

double discountedTail(const Model& model, int horizon) {
  const double g = model.discount;
  return g <= 0 ? 0.0 : largestAbsoluteReward(model) * std::pow(g, horizon) / (1 - g);
}

std::vector<char> goalStates(const Model& model) {
  const int S = model.numStates();
  std::vector<char> goal(static_cast<size_t>(S), 0);
  for (int s = 0; s < S; ++s) {
    bool reset = true;
    for (int a = 0; a < model.numActions() && reset; ++a) {
      // L1(T(s,.|a), b0) over the row's entries, plus b0's mass outside the row
      double l1 = 0, inside = 0, self = 0;
      for (SparseMatrix::InnerIterator it(model.transition[static_cast<size_t>(a)], s); it; ++it) {
        const double b = model.initialBelief[it.col()];
        l1 += std::abs(it.value() - b);
        inside += b;
        if (it.col() == s) self = it.value();
      }
      l1 += std::max(0.0, 1 - inside);
      reset = l1 < 0.01 && self < 0.5;
    }
    goal[static_cast<size_t>(s)] = reset ? 1 : 0;
  }
  return goal;
}

double studentT975(int df) {
  static constexpr double kTable[] = {12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281,
                                      2.2010,  2.1788, 2.1604, 2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860,
                                      2.0796,  2.0739, 2.0687, 2.0639, 2.0595, 2.0555, 2.0518, 2.0484, 2.0452, 2.0423};
  if (df < 1) return std::numeric_limits<double>::quiet_NaN();
  if (df <= 30) return kTable[df - 1];
  // Cornish-Fisher expansion around the normal quantile: within 1e-4 past 30
  const double z = 1.959963984540054, n = df;
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  return z + (z3 + z) / (4 * n) + (5 * z5 + 16 * z3 + 3 * z) / (96 * n * n) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * n * n * n);
}

namespace {

/// The policy as a column-major |Gamma| x |S| matrix, so that Gamma * b costs
/// |Gamma| per non-zero of b.
struct FastPolicy {
  Eigen::MatrixXd gamma;
  std::vector<int> actions;

  explicit FastPolicy(const Policy& p, const Model& m) : gamma(static_cast<Eigen::Index>(p.size()), m.numStates()) {
    for (size_t i = 0; i < p.size(); ++i) {
      if (p.vectors[i].values.size() != m.numStates())
        throw ModelError("policy: alpha vector " + std::to_string(i) + " has " +
                         std::to_string(p.vectors[i].values.size()) + " entries, the model " +
                         std::to_string(m.numStates()) + " states");
      if (p.vectors[i].action < 0 || p.vectors[i].action >= m.numActions())
        throw ModelError("policy: alpha vector " + std::to_string(i) + " has action " +
                         std::to_string(p.vectors[i].action) + ", the model " + std::to_string(m.numActions()) +
                         " actions");
      gamma.row(static_cast<Eigen::Index>(i)) = p.vectors[i].values.transpose();
      actions.push_back(p.vectors[i].action);
    }
  }

  /// scratch = Gamma u, the vectors' values at an (unnormalised) belief u.
  void values(const Vector& u, Vector& scratch) const {
    scratch.setZero(gamma.rows());
    for (Eigen::Index s = 0; s < u.size(); ++s)
      if (u[s] != 0) scratch.noalias() += u[s] * gamma.col(s);
  }

  int action(const Vector& b, Vector& scratch) const {
    values(b, scratch);
    Eigen::Index best = 0;
    scratch.maxCoeff(&best);  // first maximum, as Policy::best
    return actions[static_cast<size_t>(best)];
  }

  /// argmax_a R(b,a) + gamma sum_o max_alpha alpha.(p(o|b,a) b_ao): one step
  /// of lookahead on the vectors' value function (IR rewards do not depend
  /// on the domain action, so they leave the choice unchanged).
  int lookaheadAction(const Model& model, const std::vector<Eigen::MatrixXd>& observations, const Vector& b,
                      Vector& scratch) const {
    int bestAction = 0;
    double bestQ = -std::numeric_limits<double>::infinity();
    thread_local Vector predicted, u;  // reused across steps: no allocation per step once warm
    for (int a = 0; a < model.numActions(); ++a) {
      double q = b.dot(model.reward.col(a));
      predicted = model.transition[static_cast<size_t>(a)].transpose() * b;
      const Eigen::MatrixXd& O = observations[static_cast<size_t>(a)];
      for (int o = 0; o < model.numObservations(); ++o) {
        u = predicted.cwiseProduct(O.col(o));
        if (u.sum() <= 0) continue;
        values(u, scratch);
        q += model.discount * scratch.maxCoeff();
      }
      if (q > bestQ + 1e-12) {
        bestQ = q;
        bestAction = a;
      }
    }
    return bestAction;
  }
};

}  // namespace

EvaluateResult evaluatePolicy(const Model& model, const Policy& policy, const EvaluateOptions& options) {
  if (policy.empty()) throw ModelError("evaluate: the policy is empty");
  if (options.runs <= 0) throw InputError("evaluate: the number of runs must be positive");
  const FastPolicy fast(policy, model);
  std::vector<Eigen::MatrixXd> observations;  // dense O_a, for lookahead
  if (options.lookahead)
    for (const SparseMatrix& O : model.observation) observations.emplace_back(O);
  std::vector<char> goal;
  if (options.scoring == Scoring::Episodic) {
    goal = goalStates(model);
    if (std::find(goal.begin(), goal.end(), 1) == goal.end())
      throw InputError(
          "episodic scoring ends a run on arrival in a goal state (one every action sends back to the "
          "start distribution, as hallway's goals), and '" +
          model.name + "' has none: score it 'discounted'");
  }
  EvaluateResult result;
  result.runs = options.runs;
  result.scoring = options.scoring;
  result.horizon = options.horizon > 0 ? options.horizon : defaultHorizon(model);
  result.returns.assign(static_cast<size_t>(options.runs), 0.0);
  std::vector<int> steps(static_cast<size_t>(options.runs), 0);
  const Seeder seeder(options.seed);
  const int H = result.horizon;
  parallel::forEach(0, static_cast<size_t>(options.runs), [&](size_t run) {
    Rng rng = seeder.stream("evaluate", run);
    Vector b = model.initialBelief;
    Vector scratch;
    std::vector<int> choices;
    int s = sampleState(b, rng);
    double total = 0, discount = 1;
    int t = 0;
    for (; t < H; ++t) {
      const int a = options.lookahead ? fast.lookaheadAction(model, observations, b, scratch) : fast.action(b, scratch);
      double r = model.reward(s, a);
      if (model.hasInformationRewards()) {
        bestInformationReward(model, b, &choices);
        for (size_t i = 0; i < choices.size(); ++i)
          if (choices[i] >= 0) r += model.informationRewards[i].rewards[static_cast<size_t>(choices[i])][s];
      }
      total += discount * r;
      discount *= model.discount;
      const int next = sampleNextState(model, s, a, rng);
      // the arrival's reward is R(s,a), its expectation over s': the mean is
      // that of the realised rewards, since whether step t is reached does
      // not depend on step t's own draw
      if (!goal.empty() && goal[static_cast<size_t>(next)]) {
        ++t;
        break;
      }
      const int o = sampleObservation(model, next, a, rng);
      b = updateBelief(model, b, a, o);
      s = next;
    }
    result.returns[run] = total;
    steps[run] = t;
  });
  // deterministic reduction in run order
  double sum = 0, stepSum = 0;
  for (size_t i = 0; i < result.returns.size(); ++i) {
    sum += result.returns[i];
    stepSum += steps[i];
  }
  const double n = static_cast<double>(options.runs);
  result.mean = sum / n;
  result.meanSteps = stepSum / n;
  double ss = 0;
  for (double x : result.returns) ss += (x - result.mean) * (x - result.mean);
  result.stddev = options.runs > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  result.ci95 = options.runs > 1 ? studentT975(options.runs - 1) * result.stddev / std::sqrt(n)
                                 : std::numeric_limits<double>::quiet_NaN();
  return result;
}

}  // namespace semap::pomdp
