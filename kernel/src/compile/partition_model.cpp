// World + partition -> one factored POMDP-IR (the paper's Model section):
// robot position over the partition's waypoints, one state factor per object
// over the partition's placements plus `none` (Eqs. 8-9), move/perceive/
// doNothing (and grasp/place for a task), one information-reward factor per
// object, a yes/no observation factor per object whose probabilities come
// from inference on the knowledge base.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "compile_internal.hpp"
#include "semap/core/error.hpp"
#include "semap/pomdp/factored.hpp"
#include "semap/world/partitioning.hpp"

namespace semap::compile {
namespace {

std::string valueName(const world::WorldModel& w, int placement) { return w.placements[placement].name; }

bool inPartition(const world::Partition& partition, int placement) {
  return std::find(partition.placements.begin(), partition.placements.end(), placement) != partition.placements.end();
}

}  // namespace

bool taskHandoff(const world::WorldModel& w, const world::Partition& partition) {
  return world::taskHandsOff(w, partition);
}

CompiledPartition Compiler::compilePartition(const world::Partition& partition) {
  const world::WorldModel& w = world_;
  if (partition.placements.empty()) throw ModelError("partition '" + partition.name + "' has no placements");
  const bool task = w.objective.kind == world::Objective::Kind::Task;

  CompiledPartition out;
  out.partition = partition;
  out.waypoints = partition.placements;

  pomdp::FactoredModel m;
  m.name = partition.name;
  m.discount = w.discount;

  // ---- state factors -----------------------------------------------------
  std::vector<std::string> waypointNames;
  for (int p : out.waypoints) waypointNames.push_back(valueName(w, p));
  const int robot = m.addStateFactor("robot_at", waypointNames);
  const int numWaypoints = static_cast<int>(out.waypoints.size());

  std::vector<int> objectFactor;  // per ObjectProjection, its state factor
  for (size_t i = 0; i < w.objects.size(); ++i) {
    ObjectProjection proj;
    proj.object = static_cast<int>(i);
    for (int q : w.objects[i].placements)
      if (inPartition(partition, q))
        proj.localPlacements.push_back(q);
    // An object that can never be here has no factor: its belief here is all `none`.
    if (proj.localPlacements.empty()) continue;
    std::vector<std::string> values;
    for (int q : proj.localPlacements) values.push_back(valueName(w, q));
    values.push_back("none");
    objectFactor.push_back(m.addStateFactor(w.objects[i].name + "_at", values));
    out.objects.push_back(std::move(proj));
  }
  const int numObjects = static_cast<int>(out.objects.size());

  // The task needs both objects represented here to be solvable in this
  // partition; a partition without them still gets a gripper so the robot's
  // load is carried between partitions consistently.
  int gripper = -1;
  int carriedK = -1, targetK = -1;
  int gSize = 0;
  if (task) {
    out.hasGripper = true;
    for (int k = 0; k < numObjects; ++k) {
      if (out.objects[k].object == w.objective.carried) carriedK = k;
      if (out.objects[k].object == w.objective.target) targetK = k;
    }
    // A hand-off when the carried object may be grasped here and the target
    // may be elsewhere: the task then continues in another partition, which
    // a model of this one alone cannot see, so leaving with the object is
    // given the value of delivering it two steps later (carry_out below).
    out.handoff = taskHandoff(w, partition);
    std::vector<std::string> gripperValues{"empty", "holding", "delivered"};
    if (out.handoff) gripperValues.insert(gripperValues.end(), {"brought", "carried_out"});
    gSize = static_cast<int>(gripperValues.size());
    gripper = m.addStateFactor("gripper", gripperValues);
  }
  // held: the gripper values in which the robot holds the carried object
  auto held = [](int g) { return g == kGripperHolding || g == kGripperBrought || g == kGripperCarriedOut; };
  auto canPlace = [](int g) { return g == kGripperHolding || g == kGripperBrought; };
  // whether the carried object may be put down at a placement: its own
  // 'only at'/'only in' hold in the gripper too (a place there fails)
  auto carriedMayBeAt = [&](int placement) {
    if (!task || w.objective.carried < 0) return false;
    const auto& domain = w.objects[static_cast<size_t>(w.objective.carried)].placements;
    return std::find(domain.begin(), domain.end(), placement) != domain.end();
  };
  // whether a place at waypoint r with the target at its local value tv
  // delivers: the target stands there, and the carried object may be put there
  auto deliversAt = [&](int r, int tv) {
    return targetK >= 0 && tv < out.objects[targetK].noneValue() &&
           out.objects[targetK].localPlacements[tv] == out.waypoints[r] && carriedMayBeAt(out.waypoints[r]);
  };
  for (const auto& f : m.stateFactors) out.factorSizes.push_back(f.size());
  // Fail before any inference when the joint model could not be built anyway
  // (`semap check` asks the same question of the world).
  if (std::vector<size_t>(out.factorSizes.begin(), out.factorSizes.end()) !=
      world::partitionStateFactorSizes(w, partition))
    throw std::logic_error("partition '" + partition.name +
                           "': the compiler's state factors differ from world::partitionStateFactorSizes");
  if (const auto why = world::tooManyStates(w, partition, pomdp::kMaxFlatStates)) throw ModelError(*why);

  // ---- observation factors: added in reverse so that bit k of the joint
  // observation index is object factor k (see CompiledPartition).
  std::vector<int> obsFactor(numObjects);
  for (int k = numObjects - 1; k >= 0; --k)
    obsFactor[k] = m.addObservationFactor("seen_" + w.objects[out.objects[k].object].name, {"no", "yes"});

  // ---- actions -----------------------------------------------------------
  std::vector<int> moveAction(numWaypoints);
  for (int v = 0; v < numWaypoints; ++v) {
    moveAction[v] = m.addAction("move_" + waypointNames[v]);
    out.actions.push_back({DomainAction::Kind::Move, v, -1, m.actionNames.back()});
  }
  const int perceive = m.addAction("perceive");
  out.actions.push_back({DomainAction::Kind::Perceive, -1, -1, "perceive"});
  const int doNothing = m.addAction("doNothing");
  out.actions.push_back({DomainAction::Kind::DoNothing, -1, -1, "doNothing"});
  int grasp = -1, place = -1, carryOut = -1;
  if (task) {
    grasp = m.addAction("grasp_" + w.objects[w.objective.carried].name);
    out.actions.push_back({DomainAction::Kind::Grasp, -1, w.objective.carried, m.actionNames.back()});
    place = m.addAction("place_" + w.objects[w.objective.carried].name);
    out.actions.push_back({DomainAction::Kind::Place, -1, w.objective.carried, m.actionNames.back()});
    if (out.handoff) {
      carryOut = m.addAction("carry_out_" + w.objects[w.objective.carried].name);
      out.actions.push_back({DomainAction::Kind::CarryOut, -1, w.objective.carried, m.actionNames.back()});
    }
  }
  const int numActions = static_cast<int>(m.actionNames.size());

  // ---- transitions: deterministic navigation, static objects --------------
  for (int a = 0; a < numActions; ++a) {
    for (int f = 0; f < static_cast<int>(m.stateFactors.size()); ++f)
      m.transition(a, f) = pomdp::ConditionalTable::identity(f, m.stateFactors[f].size());
  }
  for (int v = 0; v < numWaypoints; ++v) {
    std::vector<double> oneHot(numWaypoints, 0.0);
    oneHot[v] = 1.0;
    m.transition(moveAction[v], robot) = pomdp::ConditionalTable::constant(oneHot);
  }
  if (task) {
    // gripper' | robot, carried_at, gripper under grasp: picks the carried
    // object up when the robot stands at its placement.
    auto gripperTable = [&](int action) {
      pomdp::ConditionalTable t;
      if (carriedK < 0) return pomdp::ConditionalTable::identity(gripper, gSize);
      const int cf = objectFactor[carriedK];
      const int cSize = m.stateFactors[cf].size();
      const bool withTarget = action == place && targetK >= 0;
      const int tf = withTarget ? objectFactor[targetK] : -1;
      const int tSize = withTarget ? m.stateFactors[tf].size() : 1;
      t.parents = {robot, cf, gripper};
      if (withTarget) t.parents.push_back(tf);
      t.probabilities.assign(static_cast<size_t>(numWaypoints) * cSize * gSize * tSize * gSize, 0.0);
      size_t row = 0;
      for (int r = 0; r < numWaypoints; ++r)
        for (int c = 0; c < cSize; ++c)
          for (int g = 0; g < gSize; ++g)
            for (int tv = 0; tv < tSize; ++tv, ++row) {
              int next = g;
              if (action == grasp && g == kGripperEmpty && c < cSize - 1 &&
                  out.objects[carriedK].localPlacements[c] == out.waypoints[r])
                next = kGripperHolding;
              if (action == place && canPlace(g)) {
                if (withTarget && deliversAt(r, tv)) next = kGripperDelivered;  // else the robot keeps it (see the carried object's table)
              }
              t.probabilities[row * gSize + next] = 1.0;
            }
      return t;
    };
    m.transition(grasp, gripper) = gripperTable(grasp);
    m.transition(place, gripper) = gripperTable(place);
    if (carryOut >= 0) {
      // the object grasped here leaves with the robot; nothing else changes
      pomdp::ConditionalTable t;
      t.parents = {gripper};
      t.probabilities.assign(static_cast<size_t>(gSize) * gSize, 0.0);
      for (int g = 0; g < gSize; ++g) t.probabilities[static_cast<size_t>(g) * gSize + (g == kGripperHolding ? kGripperCarriedOut : g)] = 1.0;
      m.transition(carryOut, gripper) = t;
    }
    // Placing puts the carried object down beside the target, and only there:
    // where the target is not, the robot keeps holding it (it would otherwise
    // drop the object in a room the task does not end in, and the local model
    // cannot see what that costs the partitions after it). A delivered object
    // sits at the robot's waypoint.
    if (carriedK >= 0 && targetK >= 0) {
      const int cf = objectFactor[carriedK];
      const int cSize = m.stateFactors[cf].size();
      const int tf = objectFactor[targetK];
      const int tSize = m.stateFactors[tf].size();
      pomdp::ConditionalTable t;
      t.parents = {robot, cf, gripper, tf};
      t.probabilities.assign(static_cast<size_t>(numWaypoints) * cSize * gSize * tSize * cSize, 0.0);
      size_t row = 0;
      for (int r = 0; r < numWaypoints; ++r)
        for (int c = 0; c < cSize; ++c)
          for (int g = 0; g < gSize; ++g)
            for (int tv = 0; tv < tSize; ++tv, ++row) {
              const int next = canPlace(g) && deliversAt(r, tv) ? out.objects[carriedK].localOf(out.waypoints[r]) : c;
              t.probabilities[row * cSize + next] = 1.0;
            }
      m.transition(place, cf) = t;
    }
  }

  // ---- observations: yes/no per object, probabilities by inference --------
  for (int a = 0; a < numActions; ++a)
    for (int k = 0; k < numObjects; ++k) m.observationTable(a, obsFactor[k]) = pomdp::ConditionalTable::constant({1.0, 0.0});
  for (int k = 0; k < numObjects; ++k) {
    const ObjectProjection& proj = out.objects[k];
    const int of = objectFactor[k];
    const int size = proj.numValues();
    const bool carried = task && k == carriedK;
    pomdp::ConditionalTable t;
    t.parents = {robot, of};
    if (carried) t.parents.push_back(gripper);
    const int obsGSize = carried ? gSize : 1;
    t.probabilities.assign(static_cast<size_t>(numWaypoints) * size * obsGSize * 2, 0.0);
    // `none` aggregates the object's placements outside the partition; its
    // detection probability is their average (the prior over them is uniform
    // when the model is generated; the global belief refines it at run time).
    std::vector<int> outside;
    for (int q : w.objects[proj.object].placements)
      if (proj.localOf(q) == proj.noneValue()) outside.push_back(q);
    size_t row = 0;
    for (int r = 0; r < numWaypoints; ++r) {
      const int robotPlacement = out.waypoints[r];
      for (int v = 0; v < size; ++v) {
        double pYes;
        if (v < proj.noneValue()) {
          pYes = detectionProbability(proj.object, proj.localPlacements[v], robotPlacement);
        } else if (!outside.empty()) {
          pYes = 0;
          for (int q : outside) pYes += detectionProbability(proj.object, q, robotPlacement);
          pYes /= static_cast<double>(outside.size());
        } else {
          pYes = falsePositiveProbability(proj.object, robotPlacement);
        }
        for (int g = 0; g < obsGSize; ++g, ++row) {
          // in the gripper the object is seen as if at the robot's own
          // placement, or, where it may not be, at one of its own (the same
          // distance, 0; the answer is ignored in the global update anyway)
          double p = pYes;
          if (carried && held(g)) {
            const int here =
                carriedMayBeAt(robotPlacement) ? robotPlacement : w.objects[proj.object].placements.front();
            p = detectionProbability(proj.object, here, here);
          }
          t.probabilities[row * 2 + 0] = 1.0 - p;
          t.probabilities[row * 2 + 1] = p;
        }
      }
    }
    m.observationTable(perceive, obsFactor[k]) = t;
  }

  // ---- rewards --------------------------------------------------------------
  for (int v = 0; v < numWaypoints; ++v) {
    pomdp::RewardTable r{moveAction[v], {robot}, std::vector<double>(numWaypoints, 0.0)};
    for (int from = 0; from < numWaypoints; ++from) {
      // Only doNothing is free (the paper's Rewards paragraph): a move to
      // where the robot already stands spends a step and learns nothing, so
      // it costs what a look costs; otherwise a policy may idle through it
      // instead of ending the episode.
      const double d = w.travelDistance(out.waypoints[from], out.waypoints[v]);
      r.values[from] = from == v ? -w.robot.perceiveCost : -w.robot.moveCostPerMetre * d;
    }
    m.rewards.push_back(std::move(r));
  }
  m.rewards.push_back({perceive, {}, {-w.robot.perceiveCost}});
  (void)doNothing;  // no cost nor reward: ending an episode is free (the paper's Rewards paragraph)
  if (task) {
    m.rewards.push_back({grasp, {}, {-w.robot.graspCost}});
    m.rewards.push_back({place, {}, {-w.robot.placeCost}});
    // A failed try costs failedGraspCost / failedPlaceCost more: a grasp that
    // picks nothing up (empty hand, carried object elsewhere), a place that
    // delivers nothing (the target elsewhere, or nothing in the hand).
    const double failedGrasp = w.robot.failedGraspCost, failedPlace = w.robot.failedPlaceCost;
    if (carriedK >= 0) {
      const int cf = objectFactor[carriedK];
      const int cSize = m.stateFactors[cf].size();
      if (failedGrasp != 0) {
        pomdp::RewardTable r{grasp, {robot, cf, gripper},
                             std::vector<double>(static_cast<size_t>(numWaypoints) * cSize * gSize, -failedGrasp)};
        for (int rv = 0; rv < numWaypoints; ++rv)
          for (int c = 0; c < cSize - 1; ++c)
            if (out.objects[carriedK].localPlacements[c] == out.waypoints[rv]) r.values[(rv * cSize + c) * gSize + kGripperEmpty] = 0;
        m.rewards.push_back(std::move(r));
      }
    } else if (failedGrasp != 0) {
      m.rewards.push_back({grasp, {}, {-failedGrasp}});
    }
    if (carriedK >= 0 && targetK >= 0) {
      // delivering: placing the carried object where the target stands
      const int tf = objectFactor[targetK];
      const int tSize = m.stateFactors[tf].size();
      pomdp::RewardTable r{place, {robot, gripper, tf},
                           std::vector<double>(static_cast<size_t>(numWaypoints) * gSize * tSize, -failedPlace)};
      for (int rv = 0; rv < numWaypoints; ++rv)
        for (int g = 0; g < gSize; ++g)
          for (int tv = 0; tv < tSize - 1; ++tv)
            if (canPlace(g) && deliversAt(rv, tv))
              r.values[(rv * gSize + g) * tSize + tv] = w.objective.taskReward;
      m.rewards.push_back(std::move(r));
    } else if (failedPlace != 0) {
      m.rewards.push_back({place, {}, {-failedPlace}});
    }
    if (carryOut >= 0) {
      // The hand-off's value: delivering elsewhere at the earliest two steps
      // on (a transit and a place), paid only when the target is outside and
      // the object was grasped here. It is optimistic, as any value the next
      // partition's policy can reach is at most that.
      const double handoffValue = w.discount * w.discount * w.objective.taskReward;
      if (targetK >= 0) {
        const int tf = objectFactor[targetK];
        const int tSize = m.stateFactors[tf].size();
        pomdp::RewardTable r{carryOut, {gripper, tf}, std::vector<double>(static_cast<size_t>(gSize) * tSize, 0.0)};
        r.values[static_cast<size_t>(kGripperHolding) * tSize + (tSize - 1)] = handoffValue;
        m.rewards.push_back(std::move(r));
      } else {
        pomdp::RewardTable r{carryOut, {gripper}, std::vector<double>(static_cast<size_t>(gSize), 0.0)};
        r.values[kGripperHolding] = handoffValue;
        m.rewards.push_back(std::move(r));
      }
    }
  }

  // ---- information rewards: one factor per object (information gain) ------
  if (!task) {
    const double beta = w.objective.beta;
    if (!(beta > 0 && beta < 1)) throw ModelError("objective: beta must be in (0,1), got " + number(beta));
    const double rc = w.objective.commitReward;
    const double ri = rc * beta / (1.0 - beta);
    for (int k = 0; k < numObjects; ++k)
      m.informationRewards.push_back(pomdp::InformationRewardSpec::commit(
          m, "commit_" + w.objects[out.objects[k].object].name, objectFactor[k], rc, ri));
  }

  // ---- initial belief: Eq. 9 of the initial global belief, robot at its first waypoint
  const GlobalBelief& initial = initialBelief();
  for (int k = 0; k < numObjects; ++k) {
    const ObjectProjection& proj = out.objects[k];
    std::vector<double> local(proj.numValues(), 0.0);
    const auto& domain = w.objects[proj.object].placements;
    for (size_t j = 0; j < domain.size(); ++j) local[proj.localOf(domain[j])] += initial.perObject[proj.object][j];
    m.initialBelief[objectFactor[k]] = local;
  }
  std::vector<double> robotStart(numWaypoints, 0.0);
  robotStart[0] = 1.0;
  m.initialBelief[robot] = robotStart;
  if (task) {
    std::vector<double> empty(static_cast<size_t>(gSize), 0.0);
    empty[kGripperEmpty] = 1.0;
    m.initialBelief[gripper] = empty;
  }

  out.factored = m;
  out.model = pomdp::toFlat(m);
  out.model.name = partition.name;
  return out;
}

}  // namespace semap::compile
