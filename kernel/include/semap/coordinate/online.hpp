#pragma once
/// @file `semap online`: the paper's loop (Algorithm 1) driving a robot that
/// lives outside semap, e.g. behind a ROS node, through JSON lines: semap
/// writes one request per line, the robot's side answers each request that
/// needs an answer with one line. docs/experiments.md, "Driving a robot",
/// gives the protocol.

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "semap/coordinate/environment.hpp"
#include "semap/coordinate/experiment.hpp"

namespace semap::coordinate {

/// An Environment whose actions are requests written to `out` and answered on
/// `in`. Answers that are not JSON, lack what the request asks for, or name
/// an object the world does not have throw InputError naming `inName` and
/// the line (answers about objects not asked for are ignored); an answer with
/// "error" throws Error; the end of `in`, or a write to `out` that fails (its
/// reader gone), throws StreamClosed. The robot starts at the world's start
/// placement; it knows no truth (truePlacements() is empty).
class StreamEnvironment : public Environment {
 public:
  StreamEnvironment(const world::WorldModel& world, std::istream& in, std::ostream& out,
                    std::string inName = "<stdin>");

  int step() const override { return step_; }
  void tick() override { ++step_; }
  int robotPlacement() const override { return robot_; }
  void moveRobot(int placement) override;
  std::vector<bool> look(const std::vector<int>& objects) override;
  bool grasp(int object) override;
  bool place(int beside) override;
  int held() const override { return held_; }
  bool taskComplete(int carried, int target) const override;
  std::vector<int> truePlacements() const override { return {}; }

  /// Writes one line that needs no answer (hello, belief, done).
  void tell(const nlohmann::json& message);

 private:
  struct Answer {
    nlohmann::json json;
    std::string where;  ///< "<stdin>:12: ", for messages about it
  };
  /// Writes `request`, reads the next non-blank line: JSON with `field`.
  Answer ask(const nlohmann::json& request, const char* field);
  /// As ask(field "ok"): the answer's boolean, and where it was read.
  bool askOk(const nlohmann::json& request, std::string* where = nullptr);

  const world::WorldModel& world_;
  std::istream& in_;
  std::ostream& out_;
  std::string inName_;
  int line_ = 0;
  int64_t requests_ = 0;  ///< ids given to the requests so far
  int step_ = 0;
  int robot_ = 0;
  int held_ = -1;
  std::vector<int> besideOf_;  ///< per object: the object it was last put down beside, -1 if none
};

/// The robot's side closed its stream: the run ends there.
class StreamClosed : public Error {
 public:
  using Error::Error;
  ~StreamClosed() override;
};

/// What an online run did.
struct OnlineResult {
  Trace trace;
  bool closed = false;  ///< ended because the robot's side closed its stream
};

/// What `semap online` adds to a run's options.
struct OnlineOptions {
  int steps = 0;                      ///< 0: run.steps, else the scenario's, else until the input ends
  std::string inputName = "<stdin>";  ///< how messages name the input stream
  std::string savePolicies;           ///< write the solved policies here (for a later ExperimentOptions::policies)
};

/// Loads, partitions, compiles and solves `worldPath` as `semap run` does (a
/// scenario is not needed: the house is real; `options.policies` reuses
/// solved policies), then runs the loop against the robot on `in`/`out` for
/// `online.steps` steps, or until the task is done or `in` ends. Writes a
/// hello line first, the global belief after every macro step and a done
/// line last.
OnlineResult runOnline(const std::string& worldPath, const ExperimentOptions& options, std::istream& in,
                       std::ostream& out, const OnlineOptions& online = {});

}  // namespace semap::coordinate
