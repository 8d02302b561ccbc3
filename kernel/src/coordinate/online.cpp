// `semap online`: the coordinator against a robot outside semap, one JSON
// request per line out, one JSON answer per line in.

#include "semap/coordinate/online.hpp"

#include <algorithm>
#include <istream>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>

#include "semap/core/error.hpp"
#include "semap/core/log.hpp"
#include "semap/core/seeder.hpp"

namespace semap::coordinate {

StreamClosed::~StreamClosed() = default;

StreamEnvironment::StreamEnvironment(const world::WorldModel& world, std::istream& in, std::ostream& out,
                                     std::string inName)
    : world_(world), in_(in), out_(out), inName_(std::move(inName)), besideOf_(world.objects.size(), -1) {
  const int placements = static_cast<int>(world.placements.size());
  if (world.robot.startPlacement < 0 || world.robot.startPlacement >= placements)
    throw InputError("the robot's start placement is not a placement of the world");
  robot_ = world.robot.startPlacement;
}

void StreamEnvironment::tell(const nlohmann::json& message) {
  out_ << message.dump() << '\n';
  out_.flush();
  // a pipe whose reader is gone (SIGPIPE ignored: `semap online` does) fails the write
  if (!out_) throw StreamClosed("the robot's side stopped reading the requests");
}

namespace {

/// At most 200 characters of an answer for a message: a 10 MB answer echoed
/// whole filled the robot's stderr pipe.
std::string excerpt(const std::string& text) {
  constexpr size_t kShown = 200;
  if (text.size() <= kShown) return text;
  return text.substr(0, kShown) + "... (" + std::to_string(text.size()) + " bytes)";
}

}  // namespace

StreamEnvironment::Answer StreamEnvironment::ask(const nlohmann::json& question, const char* field) {
  // every request carries an id; an answer may echo it, and then must match
  nlohmann::json request = question;
  const int64_t id = ++requests_;
  request["id"] = id;
  tell(request);
  const std::string type = request.at("type").get<std::string>();
  std::string text;
  while (true) {
    if (!std::getline(in_, text))
      throw StreamClosed(inName_ + ": closed before answering the " + type + " at step " + std::to_string(step_));
    ++line_;
    if (text.find_first_not_of(" \t\r") != std::string::npos) break;  // blank lines are skipped
  }
  Answer a;
  a.where = inName_ + ":" + std::to_string(line_) + ": ";
  try {
    a.json = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for a number like 1e999
    throw InputError(a.where + "not JSON (" + excerpt(e.what()) + "), answering " + request.dump());
  }
  // an "error" that is null or "" is no error (ROS-style answers carry the field always)
  if (a.json.is_object() && a.json.contains("error") && !a.json.at("error").is_null() &&
      a.json.at("error") != nlohmann::json(""))
    throw Error(a.where + "the robot reports an error answering the " + type + " " + std::to_string(id) + " at step " +
                std::to_string(step_) + ": " + excerpt(a.json.at("error").dump()));
  if (a.json.is_object() && a.json.contains("id") && a.json.at("id") != nlohmann::json(id))
    throw InputError(a.where + "the answer's id " + excerpt(a.json.at("id").dump()) + " is not the id of the " + type +
                     " it answers (" + std::to_string(id) + ")");
  if (!a.json.is_object() || !a.json.contains(field))
    throw InputError(a.where + "the answer to a " + type + " needs \"" + field + "\", got " + excerpt(text));
  return a;
}

bool StreamEnvironment::askOk(const nlohmann::json& request, std::string* where) {
  const Answer a = ask(request, "ok");
  if (!a.json.at("ok").is_boolean())
    throw InputError(a.where + "\"ok\" must be true or false, got " + excerpt(a.json.at("ok").dump()));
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

}  // namespace

OnlineResult runOnline(const std::string& worldPath, const ExperimentOptions& options, std::istream& in,
                       std::ostream& out, const OnlineOptions& online) {
  ExperimentOptions o = options;
  o.requireScenario = false;
  const PreparedWorld prepared = prepareWorld(worldPath, o, o.policies);
  if (!online.savePolicies.empty()) savePolicies(online.savePolicies, prepared.partitions);
  const world::WorldModel& w = prepared.world;
  StreamEnvironment robot(w, in, out, online.inputName);
  CoordinatorSettings settings = coordinatorSettings(w, o);
  if (online.steps > 0) settings.steps = online.steps;
  const bool untilClosed = settings.steps <= 0;
  if (untilClosed) settings.steps = std::numeric_limits<int>::max() / 2;
  std::unique_ptr<compile::Compiler> compiler;
  PosteriorFunction posterior = makePosterior(w, o, Seeder(o.seed).child("online").seedFor("inference"), compiler);
  Coordinator loop(w, prepared.partitions, robot, settings, posterior);

  nlohmann::json placements = nlohmann::json::array(), objects = nlohmann::json::array(),
                 partitions = nlohmann::json::array();
  for (const auto& p : w.placements) placements.push_back(p.name);
  for (const auto& ob : w.objects) objects.push_back(ob.name);
  for (const auto& p : prepared.partitions) partitions.push_back(p.compiled.partition.name);
  OnlineResult result;
  try {
    robot.tell({{"type", "hello"},
                {"world", w.name},
                {"placements", placements},
                {"objects", objects},
                {"partitions", partitions},
                {"start", w.placements[static_cast<size_t>(w.robot.startPlacement)].name},
                {"steps", untilClosed ? nlohmann::json(nullptr) : nlohmann::json(settings.steps)}});
    while (!loop.finished()) {
      loop.macroStep();
      const DecisionRecord& d = loop.trace().decisions.back();
      robot.tell({{"type", "belief"},
                  {"step", loop.step()},
                  {"partition", prepared.partitions[static_cast<size_t>(d.selected)].compiled.partition.name},
                  {"objects", beliefJson(w, loop.belief())}});
    }
  } catch (const StreamClosed& e) {
    log::info("{}; the run ends at step {}", e.what(), loop.step());
    result.closed = true;
  }
  result.trace = loop.trace();
  nlohmann::json done{{"type", "done"}, {"steps", loop.step()}, {"closed", result.closed}};
  if (settings.task) done["task_completed"] = result.trace.taskCompleted;
  if (!result.closed) {
    try {
      robot.tell(done);
    } catch (const StreamClosed& e) {
      log::info("{}", e.what());
      result.closed = true;
    }
  }
  return result;
}

}  // namespace semap::coordinate
