#pragma once
/// @file The knowledge-execution loop (Algorithm 1, Eqs. 9-13): the
/// coordinator keeps the global belief, picks a partition by the value of its
/// policy at the projected belief, hands the robot to that policy for one
/// episode, and folds the observations back into the global belief.
///
/// One macro step:
///   1. decay the global belief for the steps elapsed since the last decay (Eq. 10);
///   2. project it onto every partition with the robot at the partition's
///      entry waypoint (Eq. 9) and evaluate V_n(b^n) = max(policy_n.value(b^n),
///      stopValue(b^n)): the alpha vectors floored by the value of ending
///      the episode at once (CompiledPartition::stopValue);
///   3. select n* = argmin_n V_n (information gain) or argmax_n V_n (task),
///      passing over partitions whose last episode stopped at once while
///      another partition has not (until an episode acts again);
///   4. if the robot is outside n*, drive it to n*'s entry waypoint (one step);
///   5. run n*'s policy: domain action from the alpha vectors, IR commits
///      greedily per factor (pomdp::bestInformationReward), the local belief
///      updated by Bayes' rule (Eq. 1) after each observation, until the
///      policy picks doNothing or the step budget is spent;
///   6. update the global belief with the episode's observations: by
///      inference on the logic program (GlobalUpdate::Program, the paper's
///      way) or by lifting the local posterior through Eq. 13
///      (GlobalUpdate::Lift). Within an episode the per-step trace shows the
///      Eq. 13 lift of the local belief; the two agree where the partition's
///      model and the program coincide (tests/coordinate checks it).
/// Time: one domain action (move, perceive, grasp, place, transit) is one
/// step; an episode in which the policy at once picks doNothing idles one step.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "semap/compile/compiler.hpp"
#include "semap/coordinate/environment.hpp"
#include "semap/coordinate/metrics.hpp"
#include "semap/pomdp/policy.hpp"
#include "semap/sim/simulator.hpp"

namespace semap::coordinate {

/// One partition at run time: its compiled POMDP-IR and its solved policy.
struct PartitionPolicy {
  compile::CompiledPartition compiled;
  pomdp::Policy policy;
  std::string identity;  ///< fingerprint of model + solver + parameters (checked on resume)
};

/// How the global belief takes in an episode's observations.
enum class GlobalUpdate {
  Program,  ///< inference on the logic program with the observations as evidence
  Lift      ///< Eq. 13 applied to the partition's POMDP posterior
};
/// "program" or "lift".
std::string toString(GlobalUpdate update);
/// Parses "program" or "lift"; throws InputError otherwise.
GlobalUpdate parseGlobalUpdate(const std::string& text);

/// Knobs of the loop.
struct CoordinatorSettings {
  bool task = false;          ///< Algorithm 1's branch: argmax (task) instead of argmin (information gain)
  int carried = -1;           ///< task: the object to carry
  int target = -1;            ///< task: the object to bring it next to
  int episodeBudget = 12;     ///< at most this many domain actions per episode
  int steps = 200;            ///< run length in steps
  double decayRate = 0.02;    ///< lambda of Eq. 10, per step
  GlobalUpdate update = GlobalUpdate::Program;
  bool stopOnTaskComplete = true;  ///< end the run when the task is done
  /// The run's root seed, where the caller knows it: recorded in checkpoints,
  /// and a resume with another is refused by name (it changes the policies'
  /// identities, and the refusal would otherwise blame the model or solver).
  std::optional<uint64_t> seed;
  /// The global belief at step 0: the compiler's initialBelief() (the priors
  /// conditioned on the knowledge's evidence); unset = the world's priors.
  std::optional<compile::GlobalBelief> initialBelief;
};

/// The state after one step, for the per-step trace.
struct StepRecord {
  int step = 0;
  int partition = -1;                  ///< -1 before the first decision
  std::string action;                  ///< the domain action's name
  std::string observation;             ///< e.g. "cocacola=yes pringles=no", "-" for none
  std::vector<int> truePlacement;      ///< per object
  std::vector<double> beliefTrue;      ///< per object: global belief of its true placement
  /// per object: the global belief over its placements (WorldObject::placements' order)
  std::vector<std::vector<double>> belief;
  std::vector<double> hellinger;       ///< per object: Eq. 14 against the one-hot truth
  std::vector<std::string> commit;     ///< per object: the IR choice taken ("null", a value, "" outside)
  bool holding = false;                ///< the gripper holds the carried object
};

/// One macro decision: V_n(b^n) of every partition and the one selected.
struct DecisionRecord {
  int step = 0;
  std::vector<double> values;  ///< V_n(b^n): the policy's value floored by the value of stopping
  std::vector<char> idle;      ///< per partition: passed over, its last episode stopped at once
  int selected = -1;
};

/// Everything a run produced.
struct Trace {
  std::vector<StepRecord> steps;
  std::vector<DecisionRecord> decisions;
  bool taskCompleted = false;
  int taskCompletedStep = -1;
  int graspStep = -1;  ///< task: the step the carried object was grasped, -1 if never
  /// Steps at which an episode's global update by inference was replaced by
  /// the Eq. 13 lift of the local posterior, because the inference backend
  /// could not reach its precision (a PrecisionError, e.g. sampling's min_ess).
  std::vector<int> liftedUpdates;
  /// The looks at which the camera's answers became less likely than the
  /// sensor model predicts (CameraConsistency's alarm): the step, z and the
  /// looks it was taken over.
  struct CameraAlarm {
    int step = 0;
    double z = 0;
    int looks = 0;
  };
  std::vector<CameraAlarm> cameraAlarms;
  double cameraZ = 0;     ///< CameraConsistency::z() at the end (over the last looks)
  double cameraRunZ = 0;  ///< CameraConsistency::runZ() at the end (over every look)
  int cameraLooks = 0;    ///< looks taken in all
};

/// The global posterior of the program given the observations (Compiler::posterior).
using PosteriorFunction =
    std::function<compile::GlobalBelief(const compile::GlobalBelief&, const std::vector<compile::Observation>&)>;

/// Runs Algorithm 1 against an Environment: the simulated house
/// (sim::Simulator) or a real robot behind a bridge (StreamEnvironment).
class Coordinator {
 public:
  /// `partitions` must be non-empty, each with a non-empty policy; `posterior`
  /// is required for GlobalUpdate::Program. Throws Error otherwise. The
  /// environment must outlive the coordinator.
  Coordinator(const world::WorldModel& world, std::vector<PartitionPolicy> partitions, Environment& environment,
              CoordinatorSettings settings, PosteriorFunction posterior = {});

  /// Algorithm 1 at the current global belief (no decay, nothing executed).
  DecisionRecord decide() const;
  /// One macro step (decay, decide, episode, update); false once the run is
  /// over. In the simulated house, a step that throws leaves the loop as it
  /// was before it (belief, simulator with its random stream, trace), so a
  /// checkpoint written after the failure resumes at that step; a real robot
  /// cannot go back, so there the loop stays where the failure left it.
  bool macroStep();
  /// Macro steps until the run is over; `afterMacroStep` is called after each
  /// (e.g. to checkpoint).
  void run(const std::function<void(const Coordinator&)>& afterMacroStep = {});
  /// True when the step budget of the run is spent or the task is done.
  bool finished() const;

  const Trace& trace() const { return trace_; }
  const compile::GlobalBelief& belief() const { return belief_; }
  const std::vector<PartitionPolicy>& partitions() const { return partitions_; }
  const CoordinatorSettings& settings() const { return settings_; }
  int step() const { return environment_.step(); }

  /// The local waypoint where the robot would enter partition n (its
  /// placement if inside, else the nearest waypoint by travel distance).
  int entryWaypoint(int n) const;

  /// Writes belief, step, random streams, trace and the policies' identities
  /// to `path` atomically (a temporary file renamed over it). Throws Error on
  /// I/O failure, and when the environment is not the simulated house.
  void saveCheckpoint(const std::string& path) const;
  /// Restores a checkpoint written by saveCheckpoint. Throws InputError when
  /// the file is unreadable or its policies' identities differ from this
  /// run's, Error when the environment is not the simulated house.
  void loadCheckpoint(const std::string& path);

 private:
  /// What a macro step changes, to undo a failed one (the trace only grows,
  /// except that an episode's last row may be rewritten).
  struct Undo {
    sim::SimulatorState simulator;
    compile::GlobalBelief belief, shown;
    std::vector<char> idle;
    int lastDecayStep = 0;
    size_t steps = 0, decisions = 0, lifted = 0;
    std::optional<StepRecord> lastStep;  ///< the last row, if any
    bool taskCompleted = false;
    int taskCompletedStep = -1, graspStep = -1;
    CameraConsistency camera;  ///< the looks of an undone step do not count (audit J)
    size_t cameraAlarms = 0;
    double cameraZ = 0, cameraRunZ = 0;
    int cameraLooks = 0;
  };
  Undo undoPoint() const;
  void undo(const Undo& u);
  void recordStep(int partition, const std::string& action, const std::string& observation,
                  const std::vector<std::string>& commits);
  void runEpisode(int n);
  void liftLocal(int n, const pomdp::Vector& local, compile::GlobalBelief& into) const;
  void pinCarried(compile::GlobalBelief& belief) const;
  bool holding() const;

  const world::WorldModel& world_;
  std::vector<PartitionPolicy> partitions_;
  Environment& environment_;
  /// The environment when it is the simulated house: a failed macro step is
  /// undone and checkpoints are written only then (a real robot cannot go back).
  sim::Simulator* simulator_;
  CoordinatorSettings settings_;
  PosteriorFunction posterior_;
  compile::GlobalBelief belief_;
  /// Per partition: its last episode ended at once (its policy would rather
  /// stop), and nothing has been observed since. Selection passes over such
  /// partitions while another remains, else argmin/argmax could pick the same
  /// idle room for ever.
  std::vector<char> idle_;
  CameraConsistency camera_;     ///< are the answers as likely as the sensor model says?
  compile::GlobalBelief shown_;  ///< the belief the trace reports (within an episode: the Eq. 13 lift)
  int lastDecayStep_ = 0;
  Trace trace_;
};

}  // namespace semap::coordinate
