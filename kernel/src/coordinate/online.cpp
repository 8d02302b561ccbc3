// `semap online`: the coordinator against a robot outside semap, one JSON
// request per line out, one JSON answer per line in.

#include "semap/coordinate/online.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

#include "semap/core/error.hpp"
#include "semap/core/files.hpp"
#include "semap/core/log.hpp"
#include "semap/core/seeder.hpp"
#include "semap/core/text.hpp"

namespace semap::coordinate {

StreamClosed::~StreamClosed() = default;

StreamEnvironment::StreamEnvironment(const world::WorldModel& world, std::istream& in, std::ostream& out,
                                     std::string inName)
    : StreamEnvironment(world, std::make_unique<StreamAnswers>(in), nullptr, out, std::move(inName), 0) {}

StreamEnvironment::StreamEnvironment(const world::WorldModel& world, AnswerSource& in, std::ostream& out,
                                     std::string inName, double answerTimeout)
    : StreamEnvironment(world, nullptr, &in, out, std::move(inName), answerTimeout) {}

StreamEnvironment::StreamEnvironment(const world::WorldModel& world, std::unique_ptr<AnswerSource> owned,
                                     AnswerSource* in, std::ostream& out, std::string inName, double answerTimeout)
    : world_(world),
      owned_(std::move(owned)),
      in_(owned_ ? owned_.get() : in),
      out_(out),
      inName_(std::move(inName)),
      answerTimeout_(answerTimeout),
      besideOf_(world.objects.size(), -1) {
  const int placements = static_cast<int>(world.placements.size());
  if (world.robot.startPlacement < 0 || world.robot.startPlacement >= placements)
    throw InputError("the robot's start placement is not a placement of the world");
  robot_ = world.robot.startPlacement;
}

StreamEnvironment::Listener::~Listener() = default;

void StreamEnvironment::tell(const nlohmann::json& message) {
  // bytes that are not UTF-8 (a robot's text quoted in an error) are replaced, never thrown over
  out_ << message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  out_.flush();
  // a pipe whose reader is gone (SIGPIPE ignored: `semap online` does) fails the write
  if (!out_) {
    outputClosed_ = true;
    throw StreamClosed("the robot's side stopped reading the requests");
  }
  if (listener_) listener_->wrote(message);
}

namespace {

/// At most 200 characters of an answer for a message: a 10 MB answer echoed
/// whole filled the robot's stderr pipe.
std::string excerpt(const std::string& text) {
  constexpr size_t kShown = 200;
  if (text.size() <= kShown) return text;
  return text.substr(0, kShown) + "... (" + std::to_string(text.size()) + " bytes)";
}

std::string seconds(double s) {
  std::ostringstream out;
  out << s;
  return out.str();
}

/// Parses one answer; a key named twice in one object is refused (JSON
/// leaves duplicates open, and nlohmann keeps the last: {"ok":false,"ok":true}
/// read as true).
nlohmann::json parseAnswer(const std::string& text, const std::string& where) {
  std::vector<std::set<std::string>> keys;  // per open object, the keys seen so far
  auto refuseDuplicates = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      keys.emplace_back();
    } else if (event == Event::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (event == Event::key && !keys.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!keys.back().insert(key).second)
        throw InputError(where + "the answer names \"" + excerpt(key) + "\" twice: " + excerpt(text));
    }
    return true;
  };
  return nlohmann::json::parse(text, refuseDuplicates);
}

}  // namespace

StreamEnvironment::Answer StreamEnvironment::ask(const nlohmann::json& question, const char* field) {
  // every request carries an id; an answer may echo it, and then must match
  nlohmann::json request = question;
  const int64_t id = ++requests_;
  request["id"] = id;
  tell(request);
  const std::string type = request.at("type").get<std::string>();
  const std::string what = "the " + type + " " + std::to_string(id) + " (step " + std::to_string(step_) + ")";
  std::string text;
  while (true) {
    switch (in_->next(text, answerTimeout_)) {
      case AnswerSource::Status::Line:
        break;
      case AnswerSource::Status::Closed:
        throw StreamClosed(inName_ + ": closed before answering the " + type + " at step " + std::to_string(step_));
      case AnswerSource::Status::TimedOut:
        throw AnswerTimeout(inName_ + ": no answer to " + what + " within " + seconds(answerTimeout_) +
                            " s (--answer-timeout)");
      case AnswerSource::Status::Interrupted:
        throw Interrupted("stopped while waiting for the answer to " + what);
      case AnswerSource::Status::TooLong:
        ++line_;
        if (listener_) listener_->dropped(line_);
        throw InputError(inName_ + ":" + std::to_string(line_) + ": an answer too long (more than 16 MiB), answering " +
                         what);
    }
    ++line_;
    if (listener_) listener_->read(text, line_);
    if (text.find_first_not_of(" \t\r") != std::string::npos) break;  // blank lines are skipped
  }
  Answer a;
  a.where = inName_ + ":" + std::to_string(line_) + ": ";
  const size_t nul = text.find('\0');
  if (nul != std::string::npos)
    throw InputError(a.where + "a NUL byte at column " + std::to_string(nul + 1) + ", answering " + request.dump());
  // JSON text is UTF-8 (RFC 8259); a Latin-1 byte from a robot's message was taken, then made every later
  // dump of it throw
  const size_t bad = firstInvalidUtf8(text);
  if (bad != std::string::npos) {
    char code[8];
    std::snprintf(code, sizeof code, "0x%02X", static_cast<unsigned char>(text[bad]));
    throw InputError(a.where + "not UTF-8 (the byte " + code + " at byte " + std::to_string(bad + 1) +
                     "; JSON text is UTF-8), answering " + request.dump());
  }
  try {
    a.json = parseAnswer(text, a.where);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for a number like 1e999
    throw InputError(a.where + "not JSON (" + excerpt(e.what()) + "), answering " + request.dump());
  }
  // an "error" that is null, "" or false is no error (ROS-style answers carry the field always)
  if (a.json.is_object() && a.json.contains("error") && !a.json.at("error").is_null() &&
      a.json.at("error") != nlohmann::json("") && a.json.at("error") != nlohmann::json(false))
    throw Error(a.where + "the robot reports an error answering the " + type + " " + std::to_string(id) + " at step " +
                std::to_string(step_) + ": " + excerpt(a.json.at("error").dump()));
  if (a.json.is_object() && a.json.contains("id") && a.json.at("id") != nlohmann::json(id))
    throw InputError(a.where + "the answer's id " + excerpt(a.json.at("id").dump()) + " is not the id of the " + type +
                     " it answers (" + std::to_string(id) + ")");
  if (!a.json.is_object() || !a.json.contains(field))
    throw InputError(a.where + "the answer to a " + type + " needs \"" + field + "\", got " + excerpt(text));
  a.id = id;  // answered_ once the caller has taken its fields: one it refuses ends the run unanswered
  return a;
}

bool StreamEnvironment::askOk(const nlohmann::json& request, std::string* where) {
  const Answer a = ask(request, "ok");
  if (!a.json.at("ok").is_boolean())
    throw InputError(a.where + "\"ok\" must be true or false, got " + excerpt(a.json.at("ok").dump()));
  answered_ = a.id;
  if (where) *where = a.where;
  return a.json.at("ok").get<bool>();
}

void StreamEnvironment::moveRobot(int placement) {
  const std::string to = world_.placements.at(static_cast<size_t>(placement)).name;
  std::string where;
  if (!askOk({{"type", "move"}, {"step", step_}, {"to", to}}, &where))
    throw Error(where + "the robot could not reach '" + to + "' at step " + std::to_string(step_) +
                " (the models' navigation is deterministic: a move must succeed)");
  robot_ = placement;
}

std::vector<bool> StreamEnvironment::look(const std::vector<int>& objects) {
  std::vector<std::string> names;
  for (int o : objects) names.push_back(world_.objects.at(static_cast<size_t>(o)).name);
  const Answer a = ask({{"type", "look"},
                        {"step", step_},
                        {"at", world_.placements.at(static_cast<size_t>(robot_)).name},
                        {"objects", names}},
                       "seen");
  const nlohmann::json& seen = a.json.at("seen");
  if (!seen.is_object()) throw InputError(a.where + "\"seen\" must map each object asked for to true or false");
  // answers for objects not asked for are ignored (a bridge may report all it sees); unknown names are typos
  for (auto it = seen.begin(); it != seen.end(); ++it)
    if (world_.findObject(it.key()) < 0)
      throw InputError(a.where + "\"seen\" names '" + excerpt(it.key()) + "', which is no object of world '" +
                       world_.name + "'");
  std::vector<bool> out;
  for (const auto& n : names) {
    if (!seen.contains(n) || !seen.at(n).is_boolean())
      throw InputError(a.where + "\"seen\" needs true or false for '" + n + "'");
    out.push_back(seen.at(n).get<bool>());
  }
  answered_ = a.id;
  return out;
}

bool StreamEnvironment::grasp(int object) {
  if (held_ >= 0) return false;  // the gripper is full: nothing to ask
  const bool ok = askOk({{"type", "grasp"},
                         {"step", step_},
                         {"at", world_.placements.at(static_cast<size_t>(robot_)).name},
                         {"object", world_.objects.at(static_cast<size_t>(object)).name}});
  if (ok) {
    held_ = object;
    besideOf_[static_cast<size_t>(object)] = -1;
  }
  return ok;
}

bool StreamEnvironment::place(int beside) {
  if (held_ < 0) return false;  // nothing to put down
  nlohmann::json request{{"type", "place"},
                         {"step", step_},
                         {"at", world_.placements.at(static_cast<size_t>(robot_)).name},
                         {"object", world_.objects.at(static_cast<size_t>(held_)).name}};
  request["beside"] = beside >= 0 ? nlohmann::json(world_.objects.at(static_cast<size_t>(beside)).name) : nullptr;
  const bool ok = askOk(request);
  if (ok) {
    besideOf_[static_cast<size_t>(held_)] = beside;
    held_ = -1;
  }
  return ok;
}

bool StreamEnvironment::taskComplete(int carried, int target) const {
  if (carried < 0 || target < 0 || held_ == carried) return false;
  return besideOf_.at(static_cast<size_t>(carried)) == target;
}

namespace {

nlohmann::json beliefJson(const world::WorldModel& w, const compile::GlobalBelief& belief) {
  nlohmann::json objects = nlohmann::json::object();
  for (size_t i = 0; i < w.objects.size(); ++i) {
    nlohmann::json at = nlohmann::json::object();
    for (size_t k = 0; k < w.objects[i].placements.size(); ++k)
      at[w.placements[static_cast<size_t>(w.objects[i].placements[k])].name] = belief.perObject[i][k];
    objects[w.objects[i].name] = at;
  }
  return objects;
}

/// transcript.jsonl: every line written and read, with the seconds since
/// the run's start, flushed line by line so that a run that is killed keeps
/// its record up to there.
class Transcript : public StreamEnvironment::Listener {
 public:
  explicit Transcript(const std::string& path) : path_(path), start_(std::chrono::steady_clock::now()) {
    errno = 0;
    out_.open(path);
    if (!out_)
      throw InputError(path + ": cannot open file for writing" +
                       (errno ? std::string(" (") + std::strerror(errno) + ")" : ""));
  }
  void wrote(const nlohmann::json& message) override { put({{"t", now()}, {"semap", message}}); }
  void dropped(int line) override {
    put({{"t", now()}, {"line", line}, {"robot", nullptr}, {"dropped", "longer than 16 MiB"}});
  }
  /// The run starts at the hello line: `t` counts from there.
  void start() { start_ = std::chrono::steady_clock::now(); }
  void read(const std::string& text, int line) override {
    // the text as read: an answer need not be JSON (what the robot sent is what a record keeps)
    constexpr size_t kKept = size_t{1} << 16;
    nlohmann::json entry{{"t", now()}, {"line", line}, {"robot", text.size() <= kKept ? text : text.substr(0, kKept)}};
    if (text.size() > kKept) entry["bytes"] = text.size();
    put(entry);
  }

 private:
  double now() const {
    return std::round(std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() * 1e3) / 1e3;
  }
  void put(const nlohmann::json& entry) {
    // bytes that are not UTF-8 are replaced, not thrown over
    out_ << entry.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    out_.flush();
    if (!out_) throw Error(path_ + ": write error (the run's transcript)");
  }
  std::string path_;
  std::ofstream out_;
  std::chrono::steady_clock::time_point start_;
};

/// steps.csv, decisions.csv and manifest.json of `online.outDir` (the
/// transcript is written as the run goes).
void writeRecord(const std::string& dir, const PreparedWorld& prepared, const std::vector<std::string>& names,
                 const ExperimentOptions& options, const std::string& worldPath, const OnlineOptions& online,
                 OnlineResult& result, const std::string& failure) {
  writeStepCsv(dir + "/steps.csv", prepared.world, names, result.trace);
  writeBeliefCsv(dir + "/beliefs.csv", prepared.world, result.trace);
  writeDecisionCsv(dir + "/decisions.csv", names, result.trace);
  nlohmann::json manifest = manifestBase(prepared, options, worldPath);
  manifest["kind"] = "online";
  manifest.erase("scenario");  // a real house: no scenario, no true error factor
  manifest.erase("error_factor");
  manifest["input"] = online.inputName;
  manifest["output"] = online.outputName;
  manifest["steps"] = result.steps;
  manifest["reason"] = result.reason;
  if (prepared.world.objective.kind == world::Objective::Kind::Task)
    manifest["task_completed"] = result.trace.taskCompleted;
  manifest["failed"] = !failure.empty();
  if (!failure.empty()) manifest["error"] = failure;
  manifest["answer_timeout"] = std::isfinite(online.answerTimeout) && online.answerTimeout > 0
                                   ? nlohmann::json(online.answerTimeout)
                                   : nlohmann::json(nullptr);
  manifest["outputs"] = {"transcript.jsonl", "steps.csv", "beliefs.csv", "decisions.csv"};
  writeFileAtomically(dir + "/manifest.json", [&](std::ostream& f) {
    f << manifest.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  });
  result.outDir = dir;
}

}  // namespace

OnlineResult runOnline(const std::string& worldPath, const ExperimentOptions& options, std::istream& in,
                       std::ostream& out, const OnlineOptions& online) {
  StreamAnswers answers(in);
  return runOnline(worldPath, options, answers, out, online);
}

OnlineResult runOnline(const std::string& worldPath, const ExperimentOptions& options, AnswerSource& in,
                       std::ostream& out, const OnlineOptions& online) {
  ExperimentOptions o = options;
  o.requireScenario = false;
  // a folder that cannot hold the record is refused before minutes of solving
  std::unique_ptr<Transcript> transcript;
  if (!online.outDir.empty()) {
    createRunFolder(online.outDir, online.overwrite);
    transcript = std::make_unique<Transcript>(online.outDir + "/transcript.jsonl");
  }
  const PreparedWorld prepared = prepareWorld(worldPath, o, o.policies);
  if (!online.savePolicies.empty()) savePolicies(online.savePolicies, prepared);
  const world::WorldModel& w = prepared.world;
  StreamEnvironment robot(w, in, out, online.inputName, online.answerTimeout);
  if (transcript) robot.setListener(transcript.get());
  CoordinatorSettings settings = coordinatorSettings(w, o);
  settings.initialBelief = prepared.initialBelief;
  if (online.steps > 0) settings.steps = online.steps;
  const bool untilClosed = settings.steps <= 0;
  if (untilClosed) settings.steps = std::numeric_limits<int>::max() / 2;
  std::unique_ptr<compile::Compiler> compiler;
  PosteriorFunction posterior = makePosterior(w, o, Seeder(o.seed).child("online").seedFor("inference"), compiler);
  Coordinator loop(w, prepared.partitions, robot, settings, posterior);

  nlohmann::json placements = nlohmann::json::array(), objects = nlohmann::json::array(),
                 partitions = nlohmann::json::array();
  std::vector<std::string> names;
  for (const auto& p : w.placements) placements.push_back(p.name);
  for (const auto& ob : w.objects) objects.push_back(ob.name);
  for (const auto& p : prepared.partitions) {
    partitions.push_back(p.compiled.partition.name);
    names.push_back(p.compiled.partition.name);
  }
  auto stopped = [&] { return online.stop && *online.stop; };
  OnlineResult result;
  std::exception_ptr failure;
  std::string failureMessage;
  if (online.onReady) online.onReady();
  if (transcript) transcript->start();
  try {
    robot.tell({{"type", "hello"},
                {"world", w.name},
                {"placements", placements},
                {"objects", objects},
                {"partitions", partitions},
                {"start", w.placements[static_cast<size_t>(w.robot.startPlacement)].name},
                {"steps", untilClosed ? nlohmann::json(nullptr) : nlohmann::json(settings.steps)}});
    while (!loop.finished()) {
      if (stopped()) throw Interrupted("stopped between macro steps");
      const size_t alarms = loop.trace().cameraAlarms.size();
      loop.macroStep();
      for (size_t k = alarms; k < loop.trace().cameraAlarms.size(); ++k) {
        const auto& a = loop.trace().cameraAlarms[k];
        log::warn(
            "step {}: the camera's answers are less likely than the sensor model predicts (z = {:.1f} over "
            "the last {} looks): is the sensor block right, or has something moved unseen?",
            a.step, a.z, a.looks);
      }
      const DecisionRecord& d = loop.trace().decisions.back();
      robot.tell({{"type", "belief"},
                  {"step", loop.step()},
                  {"partition", names[static_cast<size_t>(d.selected)]},
                  {"objects", beliefJson(w, loop.belief())}});
    }
    result.reason = settings.task && loop.trace().taskCompleted ? "task_completed" : "steps";
  } catch (const StreamClosed& e) {
    log::info("{}; the run ends during step {}", e.what(), loop.step());
    result.closed = !robot.outputClosed();
    result.reason = robot.outputClosed() ? "output_closed" : "input_closed";
  } catch (const Interrupted& e) {
    log::warn("{}; the run ends during step {}", e.what(), loop.step());
    result.interrupted = true;
    result.reason = "interrupted";
  } catch (const Error& e) {  // a bad answer, a timeout, a failed step: in the done line and the record, then thrown
    failure = std::current_exception();
    failureMessage = *e.what() ? e.what() : "an error without a message";
    result.reason = "error";
  }
  result.trace = loop.trace();
  // the last complete step: a look still waiting for its answer has its action counted, not done
  result.steps = result.trace.steps.empty() ? 0 : result.trace.steps.back().step;
  nlohmann::json done{{"type", "done"}, {"steps", result.steps}, {"closed", result.closed}, {"reason", result.reason}};
  if (settings.task) done["task_completed"] = result.trace.taskCompleted;
  if (failure) done["error"] = failureMessage;
  done["last_answered"] = robot.lastAnswered();
  done["camera_z"] = result.trace.cameraZ;
  done["camera_run_z"] = result.trace.cameraRunZ;
  done["camera_alarms"] = result.trace.cameraAlarms.size();
  if (!robot.outputClosed()) {
    try {
      robot.tell(done);
    } catch (const StreamClosed& e) {
      log::info("{}", e.what());
      if (!failure) result.reason = "output_closed";
    }
  }
  if (!online.outDir.empty()) {
    try {
      writeRecord(online.outDir, prepared, names, o, worldPath, online, result, failureMessage);
    } catch (const Error& e) {
      if (!failure) throw;
      log::error("the run's record in {} is incomplete: {}", online.outDir, e.what());  // the run's own error goes on
    }
  }
  if (failure) std::rethrow_exception(failure);
  return result;
}

}  // namespace semap::coordinate
