#include "sarsop_engine.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"

namespace semap::sarsop {

namespace {
// Relative gap at the root under which the bounds are equal up to rounding:
// a few dozen ulps (1e-9 declared tiger + 1e10, a gap of 107, converged, audit P).
constexpr double kRoundingGap = 1e-14;
// Finest belief quantum: masses closer than a few ulps of 1 are one belief.
constexpr double kFinestQuantum = 1e-15;
// A change of a bound by less than this is rounding, not an improvement:
// relative, so that values of 1e-11 improve too (an absolute floor of 1e-12
// froze them at the blind bound, audit P).
double noise(double value) { return 1e-12 * std::abs(value); }
// Work (roughly, multiply-adds) below which a parallel loop costs more than it saves.
constexpr size_t kParallelWork = 20000;
// Fewest new vectors that justify a prune (its cost is a pass over the tree).
constexpr double kMinPruneGrowth = 32;
}  // namespace

SarsopEngine::SarsopEngine(const pomdp::Model& model, SarsopOptions options, const std::function<bool()>& stop)
    : model_(model), options_(options), context_(model, stop), lower_(model.numStates()), tree_(model.numActions()) {}

bool SarsopEngine::useParallel(size_t work) const {
  return options_.parallel && !parallel::serial() && work >= kParallelWork;
}

bool SarsopEngine::selfLoop(int node, const ActionBranch& br) const {
  const ObservationEdge* first = tree_.edgesBegin(br);
  return tree_.edgesEnd(br) - first == 1 && first->child == node;
}

bool SarsopEngine::waitsForever(int node, int action) const {
  return stationary_[static_cast<size_t>(action)] && selfLoop(node, tree_.branch(node, action));
}

namespace {
// T_a = I and one observation possible after a (the model's rows sum to 1,
// so it is certain from every state).
bool isStationary(const pomdp::BackupContext& context, int action) {
  if (context.possibleObservations(action).size() != 1) return false;
  const pomdp::SparseMatrix& T = context.transition(action);
  for (int s = 0; s < T.outerSize(); ++s) {
    pomdp::SparseMatrix::InnerIterator it(T, s);
    if (!it || it.col() != s || std::abs(it.value() - 1.0) > 1e-12) return false;
    if (++it) return false;
  }
  return true;
}
}  // namespace

void SarsopEngine::lowerBatch(const std::vector<int>& nodes, bool parallel) {
  // one expansion's children (|A| |O| of them at most) fit one batch; in
  // parallel they are shared out so that every thread gets a batch (any
  // split gives the same values)
  constexpr size_t kBatch = 32;
  const size_t threads = static_cast<size_t>(std::max(1, parallel::threads()));
  const size_t size = parallel ? std::max<size_t>(1, std::min(kBatch, (nodes.size() + threads - 1) / threads)) : kBatch;
  const size_t batches = (nodes.size() + size - 1) / size;
  auto run = [&](size_t k) {
    const SparseBelief* beliefs[kBatch];
    LowerCache* caches[kBatch];
    const size_t begin = k * size, end = std::min(nodes.size(), begin + size);
    for (size_t i = begin; i < end; ++i) {
      BeliefNode& n = tree_.node(nodes[i]);
      beliefs[i - begin] = &n.belief;
      caches[i - begin] = &n.lower;
    }
    lower_.evaluate(beliefs, caches, end - begin);
  };
  if (parallel && batches > 1)
    parallel::forEach(0, batches, run);
  else
    for (size_t k = 0; k < batches; ++k) run(k);
}

double SarsopEngine::refreshLower(int node) {
  BeliefNode& n = tree_.node(node);
  const double before = n.lower.value;
  const double v = lower_.evaluate(n.belief, n.lower);
  if (v != before) bins_.update(n, v);
  return v;
}

double SarsopEngine::refreshUpper(int node) {
  BeliefNode& n = tree_.node(node);
  return upper_.evaluate(n.belief, n.upper);
}

double SarsopEngine::upperAt(const SparseBelief& b) const {
  UpperCache cache;
  return upper_.evaluate(b, cache);
}

double SarsopEngine::lowerAt(const SparseBelief& b) const {
  LowerCache cache;
  return lower_.evaluate(b, cache);
}

void SarsopEngine::initialiseNode(int node, bool withLower) {
  BeliefNode& n = tree_.node(node);
  if (withLower) lower_.evaluate(n.belief, n.lower);
  upper_.evaluate(n.belief, n.upper);
  if (context_.hasInformationRewards()) n.irValue = pomdp::bestInformationChoices(context_, n.belief, n.irChoices);
}

void SarsopEngine::initialise(const pomdp::Vector& initialBelief, const pomdp::Stopwatch& clock,
                              const pomdp::Termination& termination) {
  const double timeLimit = termination.timeLimitSeconds;
  // an early end of either iteration leaves a valid bound
  auto stop = [&] { return (termination.cancel && termination.cancel->load()) || clock.seconds() >= timeLimit; };
  const int S = model_.numStates();
  if (initialBelief.size() != S) {
    std::ostringstream msg;
    msg << "sarsop: the initial belief has " << initialBelief.size() << " entries but the model '" << model_.name
        << "' has " << S << " states";
    throw ModelError(msg.str());
  }
  const double total = initialBelief.sum();
  if (!(initialBelief.minCoeff() >= 0) || !(std::abs(total - 1.0) <= 1e-4)) {
    std::ostringstream msg;
    msg << "sarsop: the initial belief of '" << model_.name << "' is not a distribution (sum " << total << ")";
    throw ModelError(msg.str());
  }

  stationary_.assign(static_cast<size_t>(model_.numActions()), 0);
  for (int a = 0; a < model_.numActions(); ++a) stationary_[static_cast<size_t>(a)] = isStationary(context_, a);

  // lower bound: the blind policies, one vector per action
  for (const auto& alpha : pomdp::blindPolicyVectors(context_, 1e-9, 100000, stop))
    lower_.add(alpha.values, alpha.action, alpha.irChoices, -1);
  sizeAtLastPrune_ = lower_.size();

  // upper bound: corner values from the fast informed bound
  const Eigen::MatrixXd Q =
      fastInformedBound(context_, options_.fibTolerance, options_.fibTimeFraction * timeLimit, &stats_.fib, stop);
  upper_ = UpperBound(Q.rowwise().maxCoeff());

  valueMax_ = upper_.corners().maxCoeff();
  valueMin_ = std::numeric_limits<double>::infinity();
  for (uint32_t j = 0; j < lower_.size(); ++j)
    for (int s = 0; s < S; ++s) valueMin_ = std::min(valueMin_, lower_.at(s, j));
  bins_.configure(options_.sdsBins, valueMin_, valueMax_, std::log(std::max(2, S)));
  if (options_.maxDepth > 0) {
    maxDepth_ = options_.maxDepth;
  } else {
    // beyond this depth no gap can matter at the root any more: g^t span
    // under 1e-9, or under a millionth of the target gap where that is
    // smaller (values of 1e-11 had a depth of 1, and every trial stalled,
    // audit P), but not under rounding (1e-12 span)
    const double span = valueMax_ - valueMin_;
    const double g = context_.discount();
    const double negligible = std::min(1e-9, std::max(1e-6 * termination.precision, 1e-12 * span));
    maxDepth_ = g > 0 && span > 0 && negligible > 0
                    ? static_cast<int>(std::ceil(std::log(negligible / span) / std::log(g)))
                    : 1;
    maxDepth_ = std::max(1, std::min(maxDepth_, 2000));
  }

  // Beliefs closer than the quantum share a node. Sharing b' with b errs by
  // at most about |b' - b| (Vmax - Vmin) a step, 1/(1 - g) steps deep: the
  // quantum keeps that under a quarter of the target gap, and is never above
  // 1e-9 (the default, which the benchmarks and the compiled rooms keep).
  // Where it was 1e-9 on a belief that drifts by 1e-9 a step under g =
  // 0.9999, the successor merged into its own node, the branch counted as
  // "repeat forever", and V̄ fell below V* (audit P).
  {
    const double span = valueMax_ - valueMin_;
    double quantum = BeliefTree::kDefaultQuantum;
    if (span > 0) quantum = termination.precision * (1.0 - context_.discount()) / (4.0 * span);
    if (!(quantum <= BeliefTree::kDefaultQuantum)) quantum = BeliefTree::kDefaultQuantum;  // NaN too
    tree_ = BeliefTree(model_.numActions(), std::max(quantum, kFinestQuantum));
  }
  SparseBelief b0(initialBelief / total);
  bool created = false;
  root_ = tree_.findOrAdd(std::move(b0), created);
  initialiseNode(root_);
  bins_.insert(tree_.node(root_), tree_.node(root_).upper.value, tree_.node(root_).lower.value);
  expand(root_);
  backup(root_);
}

void SarsopEngine::expand(int node) {
  const size_t support = tree_.node(node).belief.size();
  const std::vector<int> created =
      tree_.expand(node, context_, useParallel(support * static_cast<size_t>(tree_.numActions()) * 8));
  auto init = [&](size_t k) { initialiseNode(created[k], false); };
  size_t work = 0;
  for (int c : created) work += tree_.node(c).belief.size();
  work *= std::max<size_t>(1, lower_.size());
  const bool parallel = useParallel(work);
  if (parallel)
    parallel::forEach(0, created.size(), init);
  else
    for (size_t k = 0; k < created.size(); ++k) init(k);
  lowerBatch(created, parallel);
  for (int c : created) {
    BeliefNode& n = tree_.node(c);
    bins_.insert(n, n.upper.value, n.lower.value);
  }
  updateBranches(node);
}

void SarsopEngine::updateBranches(int node) {
  const double g = context_.discount();
  const double ir = tree_.node(node).irValue;
  for (int a = 0; a < tree_.numActions(); ++a) {
    ActionBranch& br = tree_.branch(node, a);
    if (br.pruned) continue;
    double lo = 0, up = 0;
    for (const ObservationEdge* e = tree_.edgesBegin(br); e != tree_.edgesEnd(br); ++e) {
      lo += e->probability * refreshLower(e->child);
      up += e->probability * refreshUpper(e->child);
    }
    br.qLower = br.reward + ir + g * lo;
    br.qUpper = br.reward + ir + g * up;
    if (selfLoop(node, br)) {
      // b_a = b: V(b) = max(r + IR + g V(b), Q(b, others)) = max((r + IR)/(1 - g), Q(b, others)),
      // so the branch counts as "repeat a forever", exactly, for both bounds. Without this a
      // free waiting action, whose r + g V_upper(b) beats every costly action under a loose
      // upper bound, drew every trial into a loop at one belief.
      const double forever = (br.reward + ir) / (1.0 - g);
      br.qUpper = forever;
      if (waitsForever(node, a)) br.qLower = std::max(br.qLower, forever);
    }
  }
}

void SarsopEngine::backup(int node) {
  ++stats_.backups;
  updateBranches(node);
  const int A = tree_.numActions();
  int bestLower = -1;
  double qLowerMax = -std::numeric_limits<double>::infinity(), qUpperMax = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < A; ++a) {
    const ActionBranch& br = tree_.branch(node, a);
    if (br.qLower > qLowerMax) {
      qLowerMax = br.qLower;
      bestLower = a;
    }
    if (!br.pruned) qUpperMax = std::max(qUpperMax, br.qUpper);
  }
  if (bestLower >= 0 && tree_.branch(node, bestLower).pruned) {
    // pruned earlier, when another branch's lower bound was higher than this
    // one's upper bound; by rounding that one's has since crossed below it
    tree_.branch(node, bestLower).pruned = false;
    qUpperMax = std::max(qUpperMax, tree_.branch(node, bestLower).qUpper);
  }
  // sub-optimal action branches: their upper bound is below another's lower
  // bound. Never the branch of the best lower bound itself: where rounding
  // puts its upper bound under its own lower one (values of 1e9, from commit
  // rewards of 1e8, cross by 1e-10 relative), pruning it too left no branch
  // and an upper bound of -infinity (audit O)
  for (int a = 0; a < A; ++a) {
    ActionBranch& br = tree_.branch(node, a);
    if (a != bestLower && !br.pruned && br.qUpper < qLowerMax - noise(qLowerMax)) {
      br.pruned = true;
      ++stats_.prunedBranches;
    }
  }

  const double currentLower = refreshLower(node);
  if (qLowerMax > currentLower + noise(currentLower)) {
    // alpha = R(.,a) + IR(b) + g T_a y, y(s') = sum_o O(o|s',a) alpha_{o}(s'),
    // alpha_o the vector best at b_ao (or at b where o cannot happen)
    const ActionBranch& br = tree_.branch(node, bestLower);
    const BeliefNode& n = tree_.node(node);
    const int O = model_.numObservations();
    thread_local std::vector<uint32_t> successorVector;
    successorVector.assign(static_cast<size_t>(O), n.lower.best);
    for (const ObservationEdge* e = tree_.edgesBegin(br); e != tree_.edgesEnd(br); ++e)
      successorVector[static_cast<size_t>(e->observation)] = tree_.node(e->child).lower.best;
    const int S = model_.numStates();
    const pomdp::SparseMatrix& Ob = context_.observation(bestLower);
    Vector y(S);
    for (int s = 0; s < S; ++s) {
      const double* row = lower_.row(s);
      double v = 0;
      for (pomdp::SparseMatrix::InnerIterator it(Ob, s); it; ++it)
        v += it.value() * row[successorVector[static_cast<size_t>(it.col())]];
      y[s] = v;
    }
    Vector alpha = context_.reward(bestLower);
    const bool forever = waitsForever(node, bestLower);
    if (!forever) alpha.noalias() += context_.discount() * (context_.transition(bestLower) * y);
    std::vector<int> choices = n.irChoices;
    if (context_.hasInformationRewards()) {
      for (size_t i = 0; i < choices.size(); ++i)
        if (choices[i] >= 0) alpha += model_.informationRewards[i].rewards[static_cast<size_t>(choices[i])];
    } else {
      choices.clear();
    }
    // a stationary action repeated forever with these choices, from every state
    if (forever) alpha /= 1.0 - context_.discount();
    const uint32_t j = lower_.add(alpha, bestLower, choices, node);
    BeliefNode& m = tree_.node(node);
    // the new vector's value at b is qLowerMax up to rounding; read it exactly
    const double value = lower_.dot(j, m.belief);
    if (value > m.lower.value) {
      m.lower.value = value;
      m.lower.best = j;
    }
    m.lower.checked = static_cast<uint32_t>(lower_.size());
    bins_.update(m, m.lower.value);
  }

  // an upper bound under the lower one is rounding: the lower bound is one
  // too, so the upper bound never goes below it
  qUpperMax = std::max(qUpperMax, tree_.node(node).lower.value);
  const double currentUpper = refreshUpper(node);
  if (qUpperMax < currentUpper - noise(currentUpper)) {
    BeliefNode& m = tree_.node(node);
    upper_.kill(m.upperPoint);
    m.upperPoint = upper_.add(m.belief, qUpperMax);
    m.upper.value = qUpperMax;
  }
}

SolveResult SarsopEngine::solve(const pomdp::Vector& initialBelief, const pomdp::Termination& termination,
                                const Solver::ProgressCallback& progress) {
  const pomdp::Stopwatch clock;
  const double timeLimit = termination.timeLimitSeconds;
  SolveResult result;
  initialise(initialBelief, clock, termination);
  stats_.setupSeconds = clock.seconds();

  double lastReport = -1e300;
  auto report = [&](bool force) {
    if (!progress) return;
    const double now = clock.seconds();
    if (!force && now - lastReport < options_.progressInterval) return;
    lastReport = now;
    SolveProgress p;
    p.seconds = now;
    p.iteration = stats_.trials;
    p.lowerBound = refreshLower(root_);
    p.upperBound = refreshUpper(root_);
    p.alphaVectors = lower_.size();
    p.beliefs = tree_.size();
    progress(p);
  };
  report(true);

  for (;;) {
    const double upperAtRoot = refreshUpper(root_), lowerAtRoot = refreshLower(root_);
    // the target gap, or the gap rounding leaves on values past 1e6 (a
    // commit reward of 1e8 makes them 1e9, whose bounds stay 0.1-1 apart)
    const double roundingGap = kRoundingGap * std::max(std::abs(upperAtRoot), std::abs(lowerAtRoot));
    if (upperAtRoot - lowerAtRoot <= std::max(termination.precision, roundingGap)) {
      result.status = pomdp::SolveStatus::Converged;
      break;
    }
    if (termination.cancel && termination.cancel->load()) {
      result.status = pomdp::SolveStatus::Cancelled;
      break;
    }
    if (clock.seconds() >= timeLimit) {
      result.status = pomdp::SolveStatus::TimeLimit;
      break;
    }
    if (stats_.trials >= termination.maxIterations) {
      result.status = pomdp::SolveStatus::IterationLimit;
      break;
    }
    const double before = clock.seconds();
    trial(clock, timeLimit);
    stats_.longestTrialSeconds = std::max(stats_.longestTrialSeconds, clock.seconds() - before);
    // prune on relative growth, but not for every handful of vectors while Gamma is small
    const double grown = static_cast<double>(lower_.size()) - static_cast<double>(sizeAtLastPrune_);
    if (grown > std::max(options_.pruneGrowth * static_cast<double>(sizeAtLastPrune_), kMinPruneGrowth)) {
      const double start = clock.seconds();
      prune(clock, timeLimit);
      stats_.longestPruneSeconds = std::max(stats_.longestPruneSeconds, clock.seconds() - start);
    }
    if (upper_.wantsCompaction()) compactUpperBound();
    report(false);
  }
  if (clock.seconds() < timeLimit) prune(clock, timeLimit);
  report(true);

  result.lowerBound = refreshLower(root_);
  result.upperBound = refreshUpper(root_);
  result.policy = lower_.toPolicy();
  result.seconds = clock.seconds();
  result.iterations = stats_.trials;
  std::ostringstream note;
  note << "trials " << stats_.trials << ", backups " << stats_.backups << ", beliefs " << tree_.size()
       << ", upper-bound points " << upper_.liveSize() << ", deepest trial " << stats_.maxTrialDepth
       << ", deep-sampling steps " << stats_.deepSamples << ", prunes " << stats_.prunes << " (" << stats_.prunedVectors
       << " vectors, " << stats_.prunedBranches << " branches), longest trial " << stats_.longestTrialSeconds
       << " s, longest prune " << stats_.longestPruneSeconds << " s, set-up " << stats_.setupSeconds << " s" << ", FIB iterations " << stats_.fib.fibIterations
       << (stats_.fib.complete ? "" : " (stopped on time)");
  result.message = note.str();
  return result;
}

}  // namespace semap::sarsop
