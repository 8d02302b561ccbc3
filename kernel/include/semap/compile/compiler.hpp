#pragma once
/// @file The world compiler: a checked WorldModel becomes (a) a ProbLog
/// program holding the knowledge and the global belief, and (b) one factored
/// POMDP-IR per partition whose observation probabilities come from
/// inference on that program (the paper's "POMDP generation").
///
/// Typical use (coordinator):
///   compile::Compiler compiler(world, inferenceBackend);
///   compile::GlobalBelief belief = compile::GlobalBelief::initial(world);
///   for (auto& p : partitions) compiled.push_back(compiler.compilePartition(p));
///   ... b_n = compiled[n].projectBelief(belief, robotPlacement);          // Eq. 9
///   ... posterior = compiler.posterior(belief, observations);            // inference with evidence
///
/// Index conventions: placement and object indices are into the
/// WorldModel's vectors; "local" values are a partition's.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semap/plugin/inference.hpp"
#include "semap/pomdp/factored.hpp"
#include "semap/pomdp/model.hpp"
#include "semap/world/world_model.hpp"

namespace semap {
struct PluginSelection;  // semap/plugin/config.hpp
}

namespace semap::compile {

/// The knowledge layer's global belief (Eqs. 4–5): per object, a distribution
/// over world.objects[i].placements (same order).
struct GlobalBelief {
  std::vector<std::vector<double>> perObject;
  /// Uniform over each object's placements, or its prior when the world gives one.
  static GlobalBelief initial(const world::WorldModel& world);
  /// P(object i at global placement q) (0 when q is not in its domain).
  double probability(const world::WorldModel& world, int object, int placement) const;
};

/// Eq. 10: every object's distribution moves towards uniform by exp(-lambda*t).
void decay(GlobalBelief& belief, double lambda, double elapsedSteps);

/// One piece of evidence for the global update. A `Camera` observation: the
/// camera at `robotPlacement` answered yes (`seen`) or no for `object`, noisy
/// through the sensor law. A `Location` fact: an action whose outcome depends
/// on where `object` is (a grasp of it, a place beside it) succeeded or
/// failed at `robotPlacement`, so the object is (`seen`) or is not there, for
/// certain.
struct Observation {
  enum class Kind { Camera, Location };
  int robotPlacement = -1;
  int object = -1;
  bool seen = false;
  Kind kind = Kind::Camera;
};

/// A domain action of a partition's POMDP.
struct DomainAction {
  enum class Kind { Move, Perceive, DoNothing, Grasp, Place, CarryOut };
  Kind kind = Kind::DoNothing;
  int waypoint = -1;  ///< Move: local waypoint index (into CompiledPartition::waypoints)
  int object = -1;    ///< Grasp: global object index
  std::string name;   ///< as in the model, e.g. "move_kitchen_table"
};

/// f_{n,i} of Eq. 8 for one object in one partition.
struct ObjectProjection {
  int object = -1;                   ///< global object index
  std::vector<int> localPlacements;  ///< local value v -> global placement; value size() is `none`
  int noneValue() const { return static_cast<int>(localPlacements.size()); }
  int numValues() const { return noneValue() + 1; }
  /// Local value of a global placement: its index, or noneValue() when outside.
  int localOf(int globalPlacement) const;
};

/// The values of a task partition's gripper factor (CompiledPartition).
enum GripperValue : int {
  kGripperEmpty = 0,
  kGripperHolding = 1,
  kGripperDelivered = 2,
  kGripperBrought = 3,     ///< held since the robot entered (hand-off models only)
  kGripperCarriedOut = 4,  ///< left with what was grasped here (hand-off models only)
};

/// One partition's generated POMDP-IR and how its indices map back to the world.
/// State factors, in order: robot (over `waypoints`), then one per object in
/// `objects`, then (task objective only) the gripper (0 = empty, 1 = holding
/// the carried object, 2 = delivered; with a hand-off also 3 = brought in,
/// held since the robot entered, and 4 = carried out, see `handoff`). Flat state index: mixed radix, first factor most
/// significant. Joint observation: one yes/no bit per object factor, bit k =
/// object factor k (1 = yes).
struct CompiledPartition {
  world::Partition partition;
  std::vector<int> waypoints;             ///< robot factor value -> global placement
  std::vector<ObjectProjection> objects;  ///< the objects with a state factor here
  std::vector<int> factorSizes;           ///< sizes of the state factors in order
  bool hasGripper = false;
  /// A task partition where the target may be outside: `carry_out_<carried>`
  /// ends the episode with the object grasped here in hand and earns the
  /// task's reward, discounted by two steps, when the target is truly
  /// outside; an object brought in (gripper 3) earns nothing by leaving.
  bool handoff = false;
  /// The gripper value of a robot that enters the partition holding the
  /// carried object: 3 with a hand-off, else 1.
  int gripperBrought() const { return handoff ? kGripperBrought : kGripperHolding; }
  pomdp::FactoredModel factored;          ///< the generated factored POMDP-IR
  pomdp::Model model;                     ///< its flat form (pomdp::toFlat), one IR factor per object
  std::vector<DomainAction> actions;      ///< model action index -> meaning

  /// Local waypoint of a global placement, -1 when outside the partition.
  int localWaypoint(int globalPlacement) const;
  int encodeState(const std::vector<int>& factorValues) const;
  std::vector<int> decodeState(int state) const;
  int encodeObservation(const std::vector<bool>& seenPerObjectFactor) const;
  bool seen(int observation, int objectFactor) const { return (observation >> objectFactor) & 1; }

  /// Eq. 9: this partition's flat belief from the global one, with the robot
  /// known to be at local waypoint `robotWaypoint` (and the gripper state:
  /// holding the carried object, grasped in this partition's episode or
  /// brought in; they differ only with a hand-off).
  pomdp::Vector projectBelief(const world::WorldModel& world, const GlobalBelief& belief, int robotWaypoint,
                              bool holding = false, bool graspedHere = false) const;
  /// The marginal of object factor k (over its local values, none last) in a flat belief.
  std::vector<double> objectMarginal(const pomdp::Vector& belief, int objectFactor) const;
  /// Eq. 13: writes the partition's posterior marginal of object factor k back
  /// into the global belief (placements inside take it directly; `none`
  /// rescales the outside placements proportionally).
  void liftMarginal(const world::WorldModel& world, GlobalBelief& belief, int objectFactor,
                    const std::vector<double>& localMarginal) const;
  /// The value of ending the episode at `belief`: doNothing for ever, which
  /// changes nothing and observes nothing, so the best information-reward
  /// choices stay the best, (R(b, doNothing) + max_c R_IR(b, c)) / (1 - gamma).
  /// It is the value of a real policy, hence a lower bound of V*(b) that any
  /// solved policy can be floored with (Coordinator does).
  double stopValue(const pomdp::Vector& belief) const;
  /// The model index of doNothing, -1 when the partition has none.
  int doNothingAction() const;
};

/// The partitions of a world: its explicit ones when it declares some, else
/// those of the partitioner plugin it names, configured from the world's
/// `with` parameters. A `partitionerOverride` (a run config's or a command's
/// choice) replaces both, configured from `overrideValues` (the run config's
/// [partitioner] values, already checked against the plugin's manifest).
/// Checked: every placement in exactly one partition (ModelError otherwise).
std::vector<world::Partition> makePartitions(const world::WorldModel& world, const std::string& partitionerOverride = {},
                                             const ParamSet& overrideValues = {});
/// The partitions a run uses (`semap run`, `compile`, `stats`): the run
/// configuration's partitioner with its values when the configuration names
/// one (its `location` is set), else the world's own.
std::vector<world::Partition> makePartitions(const world::WorldModel& world, const PluginSelection& configured);

/// Whether a task partition has a hand-off (CompiledPartition::handoff): the
/// objective is a task, the carried object may be inside the partition and
/// the target may be outside it.
bool taskHandoff(const world::WorldModel& world, const world::Partition& partition);

/// Sizes of a partition's model without building it (for `semap stats`).
struct PartitionSize {
  std::string name;
  size_t states = 0;       ///< saturates at SIZE_MAX: statesExact holds the count
  double statesExact = 0;  ///< the count as a double (a whole house of 40 objects has 10^36)
  size_t domainActions = 0;
  std::vector<size_t> informationRewardChoices;  ///< per IR factor, its commit choices + null
  size_t observations = 0;
  /// Joint actions a non-factored solver would enumerate: domain x product of IR choices.
  double jointActions = 0;
};
PartitionSize partitionSize(const world::WorldModel& world, const world::Partition& partition);

/// Compiles a world; holds the inference backend used for every query.
class Compiler {
 public:
  Compiler(const world::WorldModel& world, std::shared_ptr<InferenceBackend> backend);

  /// The whole knowledge base as ProbLog text that ProbLog2 accepts: rooms,
  /// placements, distances, objects, one annotated disjunction per object over
  /// its placements carrying `belief`, the sensor model as rules, the user's
  /// clauses, and `observations` as evidence with queries for every
  /// object's location.
  std::string problogProgram(const GlobalBelief& belief, const std::vector<Observation>& observations = {}) const;

  /// P(camera says yes for `object` | object at `placement`, robot at
  /// `robotPlacement`), by inference on the program (cached).
  double detectionProbability(int object, int placement, int robotPlacement);
  /// P(camera says yes for `object` | object out of sight), by inference.
  double falsePositiveProbability(int object, int robotPlacement);

  /// The global belief before any observation: the world's priors (the
  /// belief block, uniform where it says nothing), conditioned on the
  /// evidence the world's knowledge declares (`evidence(...)` in a
  /// `knowledge { }` block), as the exported program is. Computed once; a
  /// world without knowledge costs no inference. Every partition's initial
  /// belief is projected from it, and a run starts from it. Knowledge
  /// evidence that the priors make impossible is a ModelError.
  const GlobalBelief& initialBelief();

  /// The global posterior after `observations`, by inference on the program
  /// with the observations as evidence (a perception event per camera
  /// observation, evidence on the location fact per `Location` one). Evidence
  /// the program finds impossible (P(e) = 0) is a ModelError.
  GlobalBelief posterior(const GlobalBelief& prior, const std::vector<Observation>& observations);

  /// The POMDP-IR of one partition (Eqs. 8–9 for the domains).
  CompiledPartition compilePartition(const world::Partition& partition);

  const world::WorldModel& world() const { return world_; }

 private:
  void computeDetectionTable(int object);
  /// Every object's location marginals in `g` (a program of
  /// writeLocationQueries' queries) under its evidence, shaped as `like`.
  GlobalBelief locationMarginals(const logic::GroundProgram& g, const GlobalBelief& like);

  const world::WorldModel& world_;
  std::shared_ptr<InferenceBackend> backend_;
  std::vector<double> detectionCache_;  ///< [object][placement][robot], NaN = not computed
  std::optional<GlobalBelief> initial_;  ///< initialBelief(), once computed
};

}  // namespace semap::compile
