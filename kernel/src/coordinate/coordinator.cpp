// The knowledge-execution loop (see coordinator.hpp for the macro step).

#include "semap/coordinate/coordinator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "semap/coordinate/metrics.hpp"
#include "semap/core/error.hpp"
#include "semap/core/log.hpp"
#include "semap/pomdp/belief.hpp"

namespace semap::coordinate {

std::string toString(GlobalUpdate update) { return update == GlobalUpdate::Program ? "program" : "lift"; }

GlobalUpdate parseGlobalUpdate(const std::string& text) {
  if (text == "program") return GlobalUpdate::Program;
  if (text == "lift") return GlobalUpdate::Lift;
  throw InputError("global update '" + text + "' is neither 'program' nor 'lift'");
}

namespace {

/// The observation every state gives after `action` with probability 1, or -1.
int constantObservation(const pomdp::Model& model, int action) {
  const auto& O = model.observation[action];
  int common = -1;
  for (int s = 0; s < O.outerSize(); ++s) {
    int only = -1;
    for (pomdp::SparseMatrix::InnerIterator it(O, s); it; ++it) {
      if (it.value() == 0) continue;
      if (only >= 0 || std::abs(it.value() - 1.0) > 1e-12) return -1;
      only = static_cast<int>(it.col());
    }
    if (only < 0) continue;
    if (common >= 0 && common != only) return -1;
    common = only;
  }
  return common;
}

/// Keeps only the states that agree with what the robot knows for sure (its
/// waypoint, its gripper); false when nothing is left.
bool conditionOnKnown(const compile::CompiledPartition& c, pomdp::Vector& b, int robotWaypoint, int gripper) {
  double kept = 0;
  for (int s = 0; s < b.size(); ++s) {
    if (b[s] == 0) continue;
    const auto v = c.decodeState(s);
    if (v[0] != robotWaypoint || (c.hasGripper && gripper >= 0 && v.back() != gripper))
      b[s] = 0;
    else
      kept += b[s];
  }
  if (!(kept > 0)) return false;
  b /= kept;
  return true;
}

/// The episode's evidence with the location facts that a later one
/// contradicts left out. Within an episode the program's objects stand still,
/// but a person may move one: a failed grasp at P followed by a successful
/// one, or a success at P then at Q. The latest fact about an object wins;
/// camera answers are kept as they are.
std::vector<compile::Observation> consistentEvidence(const std::vector<compile::Observation>& observations) {
  using Kind = compile::Observation::Kind;
  struct Known {
    int at = -1;              ///< a placement the object is known to be at
    std::vector<int> notAt;   ///< placements it is known not to be at
  };
  std::vector<Known> known;
  std::vector<bool> keep(observations.size(), true);
  for (size_t i = observations.size(); i-- > 0;) {
    const auto& ob = observations[i];
    if (ob.kind != Kind::Location) continue;
    if (ob.object >= static_cast<int>(known.size())) known.resize(static_cast<size_t>(ob.object) + 1);
    Known& k = known[static_cast<size_t>(ob.object)];
    const bool excluded = std::find(k.notAt.begin(), k.notAt.end(), ob.robotPlacement) != k.notAt.end();
    if (ob.seen) {
      keep[i] = k.at < 0 && !excluded;  // a later fact places it elsewhere, or says it is not here
      if (keep[i]) k.at = ob.robotPlacement;
    } else {
      keep[i] = k.at < 0 && !excluded;  // implied (known elsewhere), contradicted, or said already
      if (keep[i]) k.notAt.push_back(ob.robotPlacement);
    }
  }
  std::vector<compile::Observation> out;
  for (size_t i = 0; i < observations.size(); ++i)
    if (keep[i]) out.push_back(observations[i]);
  return out;
}

std::string actionName(const compile::CompiledPartition& c, int a) {
  if (a < static_cast<int>(c.actions.size()) && !c.actions[a].name.empty()) return c.actions[a].name;
  if (a < static_cast<int>(c.model.actionNames.size())) return c.model.actionNames[a];
  return "action" + std::to_string(a);
}

}  // namespace

Coordinator::Coordinator(const world::WorldModel& world, std::vector<PartitionPolicy> partitions,
                         Environment& environment, CoordinatorSettings settings, PosteriorFunction posterior)
    : world_(world),
      partitions_(std::move(partitions)),
      environment_(environment),
      simulator_(dynamic_cast<sim::Simulator*>(&environment)),
      settings_(settings),
      posterior_(std::move(posterior)) {
  if (partitions_.empty()) throw Error("coordinator: no partitions");
  for (const auto& p : partitions_) {
    const auto& c = p.compiled;
    if (p.policy.empty()) throw Error("coordinator: partition '" + c.partition.name + "' has an empty policy");
    if (static_cast<int>(c.actions.size()) != c.model.numActions())
      throw Error("coordinator: partition '" + c.partition.name + "' describes " + std::to_string(c.actions.size()) +
                  " of its " + std::to_string(c.model.numActions()) + " actions");
    if (c.waypoints.empty()) throw Error("coordinator: partition '" + c.partition.name + "' has no waypoints");
  }
  if (settings_.update == GlobalUpdate::Program && !posterior_)
    throw Error("coordinator: the program update needs a posterior function (the compiler's)");
  if (settings_.task && (settings_.carried < 0 || settings_.target < 0))
    throw Error("coordinator: a task needs the carried and the target object");
  if (settings_.episodeBudget < 1) throw InputError("coordinator: the episode budget must be at least 1 step");
  idle_.assign(partitions_.size(), 0);
  belief_ = settings_.initialBelief ? *settings_.initialBelief : compile::GlobalBelief::initial(world_);
  if (belief_.perObject.size() != world_.objects.size())
    throw Error("coordinator: the initial belief has " + std::to_string(belief_.perObject.size()) +
                " objects, the world " + std::to_string(world_.objects.size()));
  shown_ = belief_;
  lastDecayStep_ = environment_.step();
}

bool Coordinator::holding() const { return settings_.task && environment_.held() == settings_.carried; }

void Coordinator::pinCarried(compile::GlobalBelief& belief) const {
  if (!holding()) return;
  const auto& domain = world_.objects[settings_.carried].placements;
  auto& p = belief.perObject[settings_.carried];
  for (size_t j = 0; j < domain.size(); ++j) {
    if (domain[j] == environment_.robotPlacement()) {
      std::fill(p.begin(), p.end(), 0.0);
      p[j] = 1.0;
      return;
    }
  }
}

int Coordinator::entryWaypoint(int n) const {
  const auto& c = partitions_.at(static_cast<size_t>(n)).compiled;
  const int robot = environment_.robotPlacement();
  const int inside = c.localWaypoint(robot);
  if (inside >= 0) return inside;
  int best = 0;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (size_t w = 0; w < c.waypoints.size(); ++w) {
    const double d = world_.travelDistance(robot, c.waypoints[w]);
    if (d < bestDistance) {
      bestDistance = d;
      best = static_cast<int>(w);
    }
  }
  return best;
}

DecisionRecord Coordinator::decide() const {
  DecisionRecord d;
  d.step = environment_.step();
  for (size_t n = 0; n < partitions_.size(); ++n) {
    const auto& p = partitions_[n];
    const pomdp::Vector b = p.compiled.projectBelief(world_, belief_, entryWaypoint(static_cast<int>(n)), holding());
    // The solved lower bound, floored by the value of stopping at once: off
    // the beliefs the solver sampled the alpha vectors can undervalue a room
    // whose objects are already known, and argmin would send the robot back
    // to it for ever.
    d.values.push_back(std::max(p.policy.value(b), p.compiled.stopValue(b)));
  }
  // Algorithm 1: argmax for a task, argmin for information gain; first on
  // ties; partitions that just idled only when every partition did.
  const bool allIdle = std::all_of(idle_.begin(), idle_.end(), [](char i) { return i != 0; });
  d.idle.assign(idle_.size(), 0);
  if (!allIdle) d.idle = idle_;
  d.selected = -1;
  for (size_t n = 0; n < d.values.size(); ++n) {
    if (idle_[n] && !allIdle) continue;
    const bool better = d.selected < 0 || (settings_.task ? d.values[n] > d.values[d.selected]
                                                          : d.values[n] < d.values[d.selected]);
    if (better) d.selected = static_cast<int>(n);
  }
  return d;
}

bool Coordinator::finished() const {
  if (environment_.step() >= settings_.steps) return true;
  return settings_.task && settings_.stopOnTaskComplete && trace_.taskCompleted;
}

void Coordinator::recordStep(int partition, const std::string& action, const std::string& observation,
                             const std::vector<std::string>& commits) {
  StepRecord r;
  r.step = environment_.step();
  r.partition = partition;
  r.action = action;
  r.observation = observation;
  r.truePlacement = environment_.truePlacements();
  r.holding = holding();
  r.belief = shown_.perObject;
  if (r.truePlacement.empty()) {
    // a real house: no truth to measure against
    r.truePlacement.assign(world_.objects.size(), -1);
    r.beliefTrue.assign(world_.objects.size(), std::numeric_limits<double>::quiet_NaN());
    r.hellinger.assign(world_.objects.size(), std::numeric_limits<double>::quiet_NaN());
    for (size_t i = 0; i < world_.objects.size(); ++i) r.commit.push_back(i < commits.size() ? commits[i] : "");
    trace_.steps.push_back(std::move(r));
    return;
  }
  if (r.truePlacement.size() != world_.objects.size())
    throw Error("the environment gave " + std::to_string(r.truePlacement.size()) + " true placements for " +
                std::to_string(world_.objects.size()) + " objects");
  for (size_t i = 0; i < world_.objects.size(); ++i) {
    const auto& domain = world_.objects[i].placements;
    int truth = -1;
    for (size_t j = 0; j < domain.size(); ++j)
      if (domain[j] == r.truePlacement[i]) truth = static_cast<int>(j);
    r.beliefTrue.push_back(truth >= 0 ? shown_.perObject[i][static_cast<size_t>(truth)] : 0.0);
    r.hellinger.push_back(hellingerToTruth(shown_.perObject[i], truth));
    r.commit.push_back(i < commits.size() ? commits[i] : "");
  }
  trace_.steps.push_back(std::move(r));
}

void Coordinator::liftLocal(int n, const pomdp::Vector& local, compile::GlobalBelief& into) const {
  const auto& c = partitions_[static_cast<size_t>(n)].compiled;
  for (size_t k = 0; k < c.objects.size(); ++k) {
    if (holding() && c.objects[k].object == settings_.carried) continue;
    c.liftMarginal(world_, into, static_cast<int>(k), c.objectMarginal(local, static_cast<int>(k)));
  }
}

void Coordinator::runEpisode(int n) {
  const PartitionPolicy& p = partitions_[static_cast<size_t>(n)];
  const compile::CompiledPartition& c = p.compiled;
  const compile::GlobalBelief episodeStart = belief_;
  std::vector<compile::Observation> observations;

  // Transit into the partition: deterministic navigation, one step, no observation.
  const int entry = entryWaypoint(n);
  if (c.waypoints[entry] != environment_.robotPlacement()) {
    environment_.moveRobot(c.waypoints[entry]);
    environment_.tick();
    pinCarried(shown_);
    recordStep(n, "go_" + world_.placements[c.waypoints[entry]].name, "-", {});
  }

  // Held since the episode began (brought in) or grasped in it: the model
  // tells them apart when it has a hand-off (CompiledPartition::handoff).
  bool graspedHere = false;
  auto gripperState = [&]() -> int {
    if (holding()) return graspedHere ? compile::kGripperHolding : c.gripperBrought();
    const bool delivered = trace_.taskCompleted && c.hasGripper && c.factorSizes.back() > compile::kGripperDelivered;
    return delivered ? compile::kGripperDelivered : compile::kGripperEmpty;
  };
  pomdp::Vector b = c.projectBelief(world_, belief_, c.localWaypoint(environment_.robotPlacement()), holding());
  std::vector<int> constant(static_cast<size_t>(c.model.numActions()));
  for (int a = 0; a < c.model.numActions(); ++a) constant[a] = constantObservation(c.model, a);

  bool idled = false;
  int actions = 0;
  while (actions < settings_.episodeBudget && !finished()) {
    const int a = p.policy.action(b);
    if (a < 0 || a >= c.model.numActions())
      throw ModelError("policy of partition '" + c.partition.name + "' chose action " + std::to_string(a) +
                       " outside its model");
    std::vector<int> choices;
    pomdp::bestInformationReward(c.model, b, &choices);
    std::vector<std::string> commits(world_.objects.size());
    for (size_t k = 0; k < c.objects.size() && k < choices.size() && k < c.model.informationRewards.size(); ++k) {
      const auto& ir = c.model.informationRewards[k];
      commits[c.objects[k].object] =
          choices[k] < 0 ? "null" : (choices[k] < static_cast<int>(ir.choiceNames.size()) ? ir.choiceNames[choices[k]]
                                                                                           : std::to_string(choices[k]));
    }
    const compile::DomainAction& action = c.actions[a];
    // carry_out ends the episode as doNothing does: the robot keeps the
    // object, and the next partition selected continues the task with it.
    if (action.kind == compile::DomainAction::Kind::DoNothing || action.kind == compile::DomainAction::Kind::CarryOut) {
      if (actions == 0) {  // nothing worth doing here: the robot idles one step
        environment_.tick();
        recordStep(n, actionName(c, a), "-", commits);
        idled = true;
      }
      break;
    }
    bool graspedCarried = false;
    // A grasp with an empty hand, or a place beside the target while holding,
    // succeeds exactly where the object is: its outcome is a location fact,
    // for the program update as it is for the local belief (conditionOnKnown).
    auto learnLocation = [&](int object, bool there) {
      const auto& domain = world_.objects.at(static_cast<size_t>(object)).placements;
      const int here = environment_.robotPlacement();
      if (std::find(domain.begin(), domain.end(), here) == domain.end()) return;  // not a place it can be
      observations.push_back({here, object, there, compile::Observation::Kind::Location});
    };
    switch (action.kind) {
      case compile::DomainAction::Kind::Move:
        environment_.moveRobot(c.waypoints.at(static_cast<size_t>(action.waypoint)));
        break;
      case compile::DomainAction::Kind::Grasp: {
        const bool emptyHanded = environment_.held() < 0;
        const bool grasped = environment_.grasp(action.object);
        if (emptyHanded && action.object >= 0) learnLocation(action.object, grasped);
        graspedCarried = grasped && action.object == settings_.carried;
        if (graspedCarried) graspedHere = true;
        break;
      }
      case compile::DomainAction::Kind::Place: {
        const int target = settings_.task ? settings_.target : -1;
        const bool wasHolding = environment_.held() >= 0;
        const bool placed = environment_.place(target);
        if (wasHolding && target >= 0) learnLocation(target, placed);
        break;
      }
      default:
        break;
    }
    environment_.tick();
    ++actions;
    if (graspedCarried && trace_.graspStep < 0) trace_.graspStep = environment_.step();
    if (action.kind == compile::DomainAction::Kind::Place && settings_.task && !trace_.taskCompleted &&
        environment_.taskComplete(settings_.carried, settings_.target)) {
      trace_.taskCompleted = true;
      trace_.taskCompletedStep = environment_.step();
    }

    // The observation: the camera for perception (and for any action whose
    // model observation is informative), else the action's fixed observation.
    int o = constant[a];
    std::string observationText = "-";
    if (action.kind == compile::DomainAction::Kind::Perceive || o < 0) {
      std::vector<int> inView;
      for (const auto& po : c.objects) inView.push_back(po.object);
      const std::vector<bool> seen = environment_.look(inView);
      if (seen.size() != inView.size())
        throw Error("the environment answered " + std::to_string(seen.size()) + " camera answers for " +
                    std::to_string(inView.size()) + " objects");
      observationText.clear();
      for (size_t k = 0; k < c.objects.size(); ++k) {
        const int object = c.objects[k].object;
        if (!observationText.empty()) observationText += ' ';
        observationText += world_.objects[object].name + (seen[k] ? "=yes" : "=no");
        if (!(holding() && object == settings_.carried))
          observations.push_back({environment_.robotPlacement(), object, static_cast<bool>(seen[k])});
      }
      o = c.encodeObservation(seen);
      if (observationText.empty()) observationText = "-";
      const pomdp::Vector predicted = pomdp::observationDistribution(c.model, b, a);
      if (camera_.add(std::vector<double>(predicted.data(), predicted.data() + predicted.size()), o)) {
        trace_.cameraAlarms.push_back({environment_.step(), camera_.z(), static_cast<int>(camera_.looks())});
        log::info(
            "partition '{}', step {}: the camera's answers are less likely than the sensor model predicts "
            "(z = {:.1f} over the last {} looks)",
            c.partition.name, environment_.step(), camera_.z(), camera_.looks());
      }
      trace_.cameraZ = camera_.z();
      trace_.cameraRunZ = camera_.runZ();
      trace_.cameraLooks = static_cast<int>(camera_.runLooks());
    }
    const int robotWaypoint = c.localWaypoint(environment_.robotPlacement());
    const pomdp::Vector before = b;
    bool consistent = true;
    try {
      b = pomdp::updateBelief(c.model, b, a, o);
      consistent = conditionOnKnown(c, b, robotWaypoint, gripperState());
    } catch (const ModelError& e) {
      log::debug("{}", e.what());
      consistent = false;
    }
    if (!consistent) {
      // The model cannot explain what happened (e.g. a failed grasp it thought
      // certain): keep what the objects' marginals said and re-project with
      // the robot and gripper as they truly are.
      compile::GlobalBelief now = episodeStart;
      liftLocal(n, before, now);
      b = c.projectBelief(world_, now, robotWaypoint, holding(), graspedHere);
    }
    shown_ = episodeStart;
    liftLocal(n, b, shown_);
    pinCarried(shown_);
    recordStep(n, actionName(c, a), observationText, commits);

  }

  if (idled)
    idle_[static_cast<size_t>(n)] = 1;
  else if (!observations.empty() || actions > 0)
    std::fill(idle_.begin(), idle_.end(), 0);

  // Fold the episode into the global belief.
  if (settings_.update == GlobalUpdate::Program) {
    const std::vector<compile::Observation> evidence = consistentEvidence(observations);
    // An inference backend that cannot reach its precision (a sampler whose
    // effective sample size stays below min_ess), or camera answers that no
    // world of the program explains (an object moved within the episode
    // under a sensor without false positives: seen at one placement, then at
    // another), leave the update to the Eq. 13 lift of the local posterior,
    // which holds every observation of the episode, grasp and place outcomes
    // included; the trace counts it.
    auto lift = [&](const ModelError& e) {
      log::warn(
          "partition '{}', step {}: the global update by inference fell back to lifting the local posterior "
          "(Eq. 13): {}",
          c.partition.name, environment_.step(), e.what());
      belief_ = episodeStart;
      liftLocal(n, b, belief_);
      trace_.liftedUpdates.push_back(environment_.step());
    };
    if (evidence.empty()) {
      belief_ = episodeStart;
    } else {
      try {
        belief_ = posterior_(episodeStart, evidence);
      } catch (const PrecisionError& e) {
        lift(e);
      } catch (const ModelError& e) {
        // Certain facts the episode-start belief rules out (an object moved
        // to where it had no probability): keep the camera's answers only.
        std::vector<compile::Observation> camera;
        for (const auto& ob : evidence)
          if (ob.kind == compile::Observation::Kind::Camera) camera.push_back(ob);
        if (camera.size() == evidence.size()) {
          if (dynamic_cast<const ImpossibleEvidence*>(&e) == nullptr) throw;
          lift(e);
        } else {
          log::warn(
              "partition '{}': the program cannot explain the episode's grasp/place outcomes ({}); using the "
              "camera's answers only",
              c.partition.name, e.what());
          try {
            belief_ = camera.empty() ? episodeStart : posterior_(episodeStart, camera);
          } catch (const PrecisionError& precision) {
            lift(precision);
          } catch (const ImpossibleEvidence& impossible) {
            lift(impossible);
          }
        }
      }
    }
  } else {
    belief_ = episodeStart;
    liftLocal(n, b, belief_);
  }
  // The program knows nothing of the gripper: a carried (or delivered) object
  // is where the trace last put it.
  if (settings_.task && settings_.carried >= 0 && (holding() || trace_.taskCompleted || trace_.graspStep >= 0))
    belief_.perObject[settings_.carried] = shown_.perObject[settings_.carried];
  pinCarried(belief_);
  shown_ = belief_;
  // The last row of the episode reports the belief the knowledge layer now holds.
  if (!trace_.steps.empty() && trace_.steps.back().step == environment_.step()) {
    StepRecord last = trace_.steps.back();
    trace_.steps.pop_back();
    std::vector<std::string> commits = last.commit;
    const int lastPartition = last.partition;
    recordStep(lastPartition, last.action, last.observation, commits);
  }
}

Coordinator::Undo Coordinator::undoPoint() const {
  Undo u;
  u.simulator = simulator_->state();
  u.belief = belief_;
  u.shown = shown_;
  u.idle = idle_;
  u.lastDecayStep = lastDecayStep_;
  u.steps = trace_.steps.size();
  u.decisions = trace_.decisions.size();
  u.lifted = trace_.liftedUpdates.size();
  if (!trace_.steps.empty()) u.lastStep = trace_.steps.back();
  u.taskCompleted = trace_.taskCompleted;
  u.taskCompletedStep = trace_.taskCompletedStep;
  u.graspStep = trace_.graspStep;
  u.camera = camera_;
  u.cameraAlarms = trace_.cameraAlarms.size();
  u.cameraZ = trace_.cameraZ;
  u.cameraRunZ = trace_.cameraRunZ;
  u.cameraLooks = trace_.cameraLooks;
  return u;
}

void Coordinator::undo(const Undo& u) {
  simulator_->restore(u.simulator);
  belief_ = u.belief;
  shown_ = u.shown;
  idle_ = u.idle;
  lastDecayStep_ = u.lastDecayStep;
  trace_.steps.resize(u.steps);
  if (u.lastStep) trace_.steps.back() = *u.lastStep;
  trace_.decisions.resize(u.decisions);
  trace_.liftedUpdates.resize(u.lifted);
  trace_.taskCompleted = u.taskCompleted;
  trace_.taskCompletedStep = u.taskCompletedStep;
  trace_.graspStep = u.graspStep;
  camera_ = u.camera;
  trace_.cameraAlarms.resize(u.cameraAlarms);
  trace_.cameraZ = u.cameraZ;
  trace_.cameraRunZ = u.cameraRunZ;
  trace_.cameraLooks = u.cameraLooks;
}

bool Coordinator::macroStep() {
  if (finished()) return false;
  // The start row is the run before any macro step: it stays when the first
  // one fails and is undone.
  if (trace_.steps.empty()) recordStep(-1, "start", "-", {});
  std::optional<Undo> before;
  if (simulator_) before = undoPoint();
  try {
    compile::decay(belief_, settings_.decayRate, static_cast<double>(environment_.step() - lastDecayStep_));
    lastDecayStep_ = environment_.step();
    pinCarried(belief_);
    shown_ = belief_;
    DecisionRecord d = decide();
    trace_.decisions.push_back(d);
    runEpisode(d.selected);
  } catch (...) {
    if (before) undo(*before);
    throw;
  }
  return !finished();
}

void Coordinator::run(const std::function<void(const Coordinator&)>& afterMacroStep) {
  while (!finished()) {
    macroStep();
    if (afterMacroStep) afterMacroStep(*this);
  }
}

}  // namespace semap::coordinate
