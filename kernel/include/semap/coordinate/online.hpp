#pragma once
/// @file `semap online`: the paper's loop (Algorithm 1) driving a robot that
/// lives outside semap, e.g. behind a ROS node, through JSON lines: semap
/// writes one request per line, the robot's side answers each request that
/// needs an answer with one line. docs/experiments.md, "Driving a robot",
/// gives the protocol.

#include <csignal>
#include <functional>
#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "semap/coordinate/environment.hpp"
#include "semap/coordinate/experiment.hpp"
#include "semap/core/error.hpp"

namespace semap::coordinate {

/// Where the robot's answers come from, a line at a time.
class AnswerSource {
 public:
  enum class Status {
    Line,         ///< `line` holds the next line, without its '\n'
    Closed,       ///< the input ended
    TimedOut,     ///< no whole line within the time asked
    Interrupted,  ///< the stop flag was raised while waiting
    TooLong,      ///< a line longer than the source accepts (its text is dropped)
  };
  virtual ~AnswerSource();
  /// The next line; waits at most `timeoutSeconds` (not finite or <= 0: as
  /// long as it takes) where the source can tell time.
  virtual Status next(std::string& line, double timeoutSeconds) = 0;
};

/// The lines of a std::istream. It blocks as the stream does: no time limit,
/// no interruption (tests, string streams).
class StreamAnswers : public AnswerSource {
 public:
  explicit StreamAnswers(std::istream& in) : in_(in) {}
  Status next(std::string& line, double timeoutSeconds) override;

 private:
  std::istream& in_;
};

/// The lines of a file descriptor (stdin, a file, a named pipe), read with
/// poll(): it keeps the time limit, and stops waiting within a quarter
/// second of `*stop` becoming non-zero (a signal handler's flag). A line
/// longer than `maxLine` bytes is TooLong.
class FdAnswers : public AnswerSource {
 public:
  explicit FdAnswers(int fd, const volatile std::sig_atomic_t* stop = nullptr, size_t maxLine = size_t{16} << 20);
  Status next(std::string& line, double timeoutSeconds) override;

 private:
  int fd_;
  const volatile std::sig_atomic_t* stop_;
  size_t maxLine_;
  std::string buffer_;  ///< read, not yet handed out
  size_t scanned_ = 0;  ///< how much of buffer_ is known to hold no '\n'
  bool ended_ = false;
  bool skipping_ = false;  ///< dropping the rest of a line that was too long
};

/// No answer came within the time limit (`semap online --answer-timeout`).
class AnswerTimeout : public InputError {
 public:
  using InputError::InputError;
  ~AnswerTimeout() override;
};

/// An Environment whose actions are requests written to `out` and answered on
/// `in`. Answers that are not JSON, lack what the request asks for, or name
/// an object the world does not have (or holds a NUL byte, or names a key
/// twice) throw InputError naming `inName` and the line (answers about
/// objects not asked for are ignored); an answer with "error" throws Error;
/// the end of the input, or a write to `out` that fails (its reader gone),
/// throws StreamClosed; no answer within `answerTimeout` seconds throws
/// AnswerTimeout; a stop while waiting throws Interrupted. The robot starts
/// at the world's start placement; it knows no truth (truePlacements() is
/// empty).
class StreamEnvironment : public Environment {
 public:
  StreamEnvironment(const world::WorldModel& world, std::istream& in, std::ostream& out,
                    std::string inName = "<stdin>");
  StreamEnvironment(const world::WorldModel& world, AnswerSource& in, std::ostream& out, std::string inName = "<stdin>",
                    double answerTimeout = 0);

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
  /// Whether a write failed because the requests' reader went away.
  bool outputClosed() const { return outputClosed_; }
  /// The id of the last request whose answer was taken (0: none).
  int64_t lastAnswered() const { return answered_; }

  /// Called with every line written (a JSON object) and every line read
  /// (its text and line number), e.g. to keep a transcript.
  struct Listener {
    virtual ~Listener();
    virtual void wrote(const nlohmann::json& message) = 0;
    virtual void read(const std::string& text, int line) = 0;
    /// A line too long to keep (AnswerSource::Status::TooLong) was read as `line`.
    virtual void dropped(int line) = 0;
  };
  void setListener(Listener* listener) { listener_ = listener; }

 private:
  struct Answer {
    nlohmann::json json;
    std::string where;  ///< "<stdin>:12: ", for messages about it
    int64_t id = 0;     ///< the request's; the caller marks it answered once its fields are taken
  };
  StreamEnvironment(const world::WorldModel& world, std::unique_ptr<AnswerSource> owned, AnswerSource* in,
                    std::ostream& out, std::string inName, double answerTimeout);
  /// Writes `request`, reads the next non-blank line: JSON with `field`.
  Answer ask(const nlohmann::json& request, const char* field);
  /// As ask(field "ok"): the answer's boolean, and where it was read.
  bool askOk(const nlohmann::json& request, std::string* where = nullptr);

  const world::WorldModel& world_;
  std::unique_ptr<AnswerSource> owned_;  ///< the StreamAnswers of the std::istream constructor
  AnswerSource* in_;
  std::ostream& out_;
  std::string inName_;
  double answerTimeout_ = 0;
  Listener* listener_ = nullptr;
  bool outputClosed_ = false;
  int line_ = 0;
  int64_t requests_ = 0;  ///< ids given to the requests so far
  int64_t answered_ = 0;  ///< the id of the last request whose answer was taken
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
  bool closed = false;       ///< ended because the robot's side closed its stream
  bool interrupted = false;  ///< ended because OnlineOptions::stop was raised
  /// Why it ended, as the done line says: "steps" (the step limit),
  /// "task_completed", "input_closed", "output_closed", "interrupted".
  std::string reason;
  std::string outDir;  ///< where the record went (OnlineOptions::outDir), or empty
  int steps = 0;       ///< the step counter at the end, as the done line gives it
};

/// What `semap online` adds to a run's options.
struct OnlineOptions {
  int steps = 0;                      ///< 0: run.steps, else the scenario's, else until the input ends
  std::string inputName = "<stdin>";  ///< how messages name the input stream
  std::string outputName = "<stdout>";  ///< how the record names the requests' stream
  std::string savePolicies;           ///< write the solved policies here (for a later ExperimentOptions::policies)
  double answerTimeout = 0;           ///< seconds to wait for each answer; not finite or <= 0: for ever
  /// Raised (non-zero) to stop the run: checked between macro steps and
  /// while waiting for an answer. A signal handler's flag (SIGINT, SIGTERM).
  const volatile std::sig_atomic_t* stop = nullptr;
  /// A folder for the run's record: transcript.jsonl (every line, timed,
  /// written as it happens), steps.csv, decisions.csv, manifest.json. Empty:
  /// no record.
  std::string outDir;
  bool overwrite = false;  ///< write into an outDir that already holds a run
  /// Called once the policies are solved, just before the hello line (e.g.
  /// to install the signal handlers that raise `stop`: until then a signal
  /// may end the process as usual, with nothing to lose).
  std::function<void()> onReady;
};

/// Loads, partitions, compiles and solves `worldPath` as `semap run` does (a
/// scenario is not needed: the house is real; `options.policies` reuses
/// solved policies), then runs the loop against the robot on `in`/`out` for
/// `online.steps` steps, or until the task is done, the input ends or
/// `online.stop` is raised. Writes a hello line first, the global belief
/// after every macro step and a done line last, whatever ended the run
/// (unless the requests' reader went away); an error (a bad answer, a
/// timeout, a failed step) is in the done line and then thrown.
OnlineResult runOnline(const std::string& worldPath, const ExperimentOptions& options, AnswerSource& in,
                       std::ostream& out, const OnlineOptions& online = {});
/// As above, reading the answers from a std::istream (no time limit).
OnlineResult runOnline(const std::string& worldPath, const ExperimentOptions& options, std::istream& in,
                       std::ostream& out, const OnlineOptions& online = {});

}  // namespace semap::coordinate
