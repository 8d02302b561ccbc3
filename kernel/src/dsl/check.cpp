// Semantic checks of the world DSL and the construction of the WorldModel.
// Every check reports into the sink and carries on, so one run shows every
// problem; names that a statement with a syntax error declared are known to
// exist, so they do not cause "unknown name" errors as well.

#include "check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "semap/logic/engine.hpp"
#include "semap/plugin/parameters.hpp"
#include "semap/pomdp/factored.hpp"
#include "semap/world/partitioning.hpp"

namespace semap::dsl {
namespace {

using world::WorldModel;

std::string fmtNumber(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::string joinQuoted(const std::vector<std::string>& items, size_t limit = 8) {
  std::string out;
  for (size_t i = 0; i < items.size() && i < limit; ++i) out += (i ? ", " : "") + ("'" + items[i] + "'");
  if (items.size() > limit) out += ", ...";
  return out;
}

/// What a number stands for, which decides the units it may carry.
enum class Dim { Length, Coordinate, Volume, PerStep, PerMetre, Probability, Plain, Count };

struct UnitInfo {
  std::vector<std::pair<std::string, double>> units;  ///< accepted units and their factor to the base unit
  bool bareAllowed;
  const char* what;     ///< "a length"
  const char* example;  ///< "2.5 m"
};

UnitInfo unitInfo(Dim d) {
  switch (d) {
    case Dim::Length: return {{{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}}, false, "a length", "2.5 m"};
    case Dim::Coordinate: return {{{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}}, true, "a coordinate", "2.5 m"};
    case Dim::Volume: return {{{"l", 1.0}, {"ml", 0.001}, {"cl", 0.01}}, false, "a volume", "0.33 l"};
    case Dim::PerStep: return {{{"per step", 1.0}}, false, "a rate per step", "0.01 per step"};
    case Dim::PerMetre:
      return {{{"per m", 1.0}, {"per metre", 1.0}, {"per meter", 1.0}}, false, "a value per metre", "0.1 per m"};
    case Dim::Probability: return {{{"%", 0.01}}, true, "a probability", "0.8"};
    case Dim::Plain: return {{}, true, "a plain number", "0.1"};
    case Dim::Count: return {{}, true, "a whole number", "260"};
  }
  return {{}, true, "a number", "1"};
}

constexpr int kMaxSteps = 1000000000;  // steps of a run, and of a scenario's moves

class Checker {
 public:
  Checker(const CheckInput& in, DiagnosticSink& sink, const LoadOptions& options)
      : in_(in), sink_(sink), options_(options) {
    broken_.insert(in.brokenNames.begin(), in.brokenNames.end());
  }

  WorldModel run() {
    worldName();
    rooms();
    placements();
    connections();
    objects();
    robot();
    sensor();
    partitions();
    belief();
    objective();
    discount();
    knowledge();
    scenarios();
    if (!in_.syntaxErrors) {
      reachability();
      objectsToFind();
    }
    return std::move(w_);
  }

 private:
  // ---- helpers -----------------------------------------------------------

  void error(const SourceLocation& loc, const std::string& msg, const std::string& hint = {}) {
    sink_.error(loc, msg, hint);
  }

  /// Converts a quantity to the base unit of `dim`; reports and returns false on a bad unit.
  bool value(const ast::Quantity& q, Dim dim, double& out, const std::string& what) {
    UnitInfo info = unitInfo(dim);
    if (q.unit.empty()) {
      if (!info.bareAllowed) {
        std::vector<std::string> names;
        for (auto& u : info.units) names.push_back(u.first);
        error(q.loc, "missing unit: " + what + " is " + info.what,
              "write it with its unit, e.g. '" + std::string(info.example) + "' (units: " + join(names) + ")");
        return false;
      }
      out = q.value;
    } else {
      bool found = false;
      for (auto& [u, factor] : info.units)
        if (u == q.unit) {
          out = q.value * factor;
          found = true;
        }
      if (!found) {
        std::vector<std::string> names;
        for (auto& u : info.units) names.push_back(u.first);
        std::string hint;
        if (names.empty()) {
          hint = "write the bare number, e.g. '" + std::string(info.example) + "'";
        } else {
          std::string guess = closestMatch(q.unit, names);
          hint = guess.empty() ? "units of " + std::string(info.what) + ": " + join(names)
                               : "did you mean '" + guess + "'?";
        }
        if (isKnownName(q.unit)) hint = "'" + q.unit + "' is a name here: is a ',' missing before it?";
        error(q.unitLoc,
              "'" + q.unit + "' is not a unit of " + std::string(info.what) + " (" + what + ")", hint);
        return false;
      }
    }
    if (dim == Dim::Probability && (out < 0 || out > 1)) {
      error(q.loc, what + " " + q.text + (q.unit.empty() ? "" : " " + q.unit) + " is not a probability: it must lie in [0, 1]");
      return false;
    }
    if (dim == Dim::Count && (out != std::floor(out) || out < 0)) {
      error(q.loc, what + " must be a whole number >= 0, not " + q.text);
      return false;
    }
    // magnitudes no house has: an error here instead of overflow or inf downstream
    const bool metres = dim == Dim::Coordinate || dim == Dim::Length;
    const double limit = dim == Dim::Count ? 9007199254740992.0  // 2^53: whole numbers a double holds exactly
                         : metres || dim == Dim::Volume ? 1e6    // metres, litres
                                                        : 1e12;
    // a count written in digits is compared as written: 2^53 + 1 reads as the double 2^53
    bool countTooLarge = false;
    if (dim == Dim::Count && !q.text.empty() &&
        std::all_of(q.text.begin(), q.text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      const size_t digits = q.text.size() - std::min(q.text.find_first_not_of('0'), q.text.size());
      const std::string kLimit = "9007199254740992";
      const std::string significant = q.text.substr(q.text.size() - digits);
      countTooLarge = digits > kLimit.size() || (digits == kLimit.size() && significant > kLimit);
    }
    if (!std::isfinite(out) || std::fabs(out) > limit || countTooLarge) {
      char bound[32];
      std::snprintf(bound, sizeof bound, "%g", limit);
      error(q.loc, what + " " + q.text + (q.unit.empty() ? "" : " " + q.unit) + " is out of range (at most " + bound +
                       (metres ? " m" : dim == Dim::Volume ? " l" : "") + " in magnitude)");
      return false;
    }
    return true;
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s;
  }

  bool isKnownName(const std::string& n) const {
    return roomIndex_.count(n) || placementIndex_.count(n) || objectIndex_.count(n);
  }

  /// Looks a name up in `index`; reports an unknown one with "did you mean" (unless a broken statement declared it).
  int resolve(const ast::Name& n, const std::map<std::string, int>& index, const std::string& kind) {
    auto it = index.find(n.text);
    if (it != index.end()) return it->second;
    if (broken_.count(n.text)) return -1;
    std::vector<std::string> names;
    for (auto& [k, v] : index) names.push_back(k);
    std::string hint = didYouMean(n.text, names);
    if (hint.empty()) {
      // maybe the right name of the wrong kind
      if (kind != "room" && roomIndex_.count(n.text)) hint = "'" + n.text + "' is a room, not a " + kind;
      else if (kind != "placement" && placementIndex_.count(n.text)) hint = "'" + n.text + "' is a placement, not a " + kind;
      else if (kind != "object" && objectIndex_.count(n.text)) hint = "'" + n.text + "' is an object, not a " + kind;
      else if (names.empty()) hint = "no " + kind + " is declared";
      else hint = "known " + kind + "s: " + joinQuoted(names);
    }
    error(n.loc, "unknown " + kind + " '" + n.text + "'", hint);
    return -1;
  }

  /// Declares a name in `index`; a second declaration is an error pointing at the first.
  bool declare(const ast::Name& n, std::map<std::string, int>& index, std::map<std::string, SourceLocation>& where,
               const std::string& kind, int value) {
    auto it = where.find(n.text);
    if (it != where.end()) {
      error(n.loc, "duplicate " + kind + " '" + n.text + "'", "first declared at " + it->second.str());
      return false;
    }
    where[n.text] = n.loc;
    index[n.text] = value;
    return true;
  }

  /// Settings of one kind of block (robot, sensor, ...) across files: a key
  /// given twice in one file is an error; a later file overrides an earlier
  /// one (an experiment refines its house).
  std::map<std::string, const ast::Setting*> merge(const std::vector<std::pair<const ast::File*, const std::vector<ast::Setting>*>>& blocks,
                                                    const std::vector<std::string>& allowed, const std::string& block) {
    std::map<std::string, const ast::Setting*> out;
    std::map<std::string, const ast::File*> fileOf;
    for (auto& [file, settings] : blocks)
      for (const auto& s : *settings) {
        if (std::find(allowed.begin(), allowed.end(), s.key) == allowed.end()) {
          error(s.loc, "'" + s.key + "' is not a " + block + " setting", block + " settings: " + join(allowed));
          continue;
        }
        auto it = out.find(s.key);
        if (it != out.end() && fileOf[s.key] == file) {
          error(s.loc, "'" + s.key + "' is given twice in the " + block, "first given at " + it->second->loc.str());
          continue;
        }
        out[s.key] = &s;
        fileOf[s.key] = file;
      }
    return out;
  }

  // ---- the world's parts -------------------------------------------------

  void worldName() {
    const ast::File& main = *in_.main;
    for (size_t i = 1; i < main.worldNames.size(); ++i)
      error(main.worldNames[i].loc, "the world is named twice", "first named at " + main.worldNames[0].loc.str());
    if (!main.worldNames.empty()) {
      w_.name = main.worldNames[0].text;
    } else {
      for (const auto* f : in_.files)
        if (!f->worldNames.empty()) w_.name = f->worldNames[0].text;
      if (w_.name.empty()) w_.name = std::filesystem::path(main.path).stem().string();
    }
  }

  void rooms() {
    for (const auto* f : in_.files)
      for (const auto& r : f->rooms)
        if (declare(r.name, roomIndex_, roomWhere_, "room", static_cast<int>(w_.rooms.size())))
          w_.rooms.push_back({r.name.text, r.name.loc});
  }

  bool point(const ast::Point& p, world::Point& out, const std::string& what) {
    bool ok = value(p.x, Dim::Coordinate, out.x, "the x coordinate of " + what);
    ok = value(p.y, Dim::Coordinate, out.y, "the y coordinate of " + what) && ok;
    return ok;
  }

  void placements() {
    // names first, so a misspelt room of one placement does not hide the others
    for (const auto* f : in_.files)
      for (const auto& p : f->placements) {
        world::Placement pl;
        pl.name = p.name.text;
        pl.location = p.name.loc;
        pl.room = resolve(p.room, roomIndex_, "room");
        point(p.at, pl.position, "placement '" + p.name.text + "'");
        if (declare(p.name, placementIndex_, placementWhere_, "placement", static_cast<int>(w_.placements.size())))
          w_.placements.push_back(pl);
      }
    if (w_.placements.empty() && !in_.syntaxErrors)
      error({in_.main->path, 0, 0, 1}, "the world has no placements",
            "declare furniture inside a room: room kitchen { placement kitchen_table at (1, 2) }");
    farPlacements();
  }

  /// Rooms have no extent in the language, so a mistyped coordinate
  /// (`(25, 0.5)` for `(2.5, 0.5)`) cannot be refused; a placement much
  /// farther from the rest of its room than the rest's own span, and more
  /// than 15 m, is warned of. Rooms of more than 50 placements (generated
  /// worlds, not houses) are left out: the test is cubic in a room's size.
  void farPlacements() {
    using world::distance;
    std::vector<std::vector<size_t>> byRoom(w_.rooms.size());
    for (size_t i = 0; i < w_.placements.size(); ++i)
      if (w_.placements[i].room >= 0) byRoom[static_cast<size_t>(w_.placements[i].room)].push_back(i);
    // a coordinate refused as out of range (|x| > 1e6 m, inf) has its own error
    auto placed = [&](size_t i) {
      const auto& at = w_.placements[i].position;
      return std::fabs(at.x) <= 1e6 && std::fabs(at.y) <= 1e6;
    };
    for (auto& members : byRoom) {
      members.erase(std::remove_if(members.begin(), members.end(), [&](size_t i) { return !placed(i); }),
                    members.end());
      if (members.size() < 2 || members.size() > 50) continue;
      for (size_t i : members) {
        const auto& p = w_.placements[i];
        double nearest = std::numeric_limits<double>::infinity(), span = 0;
        std::string nearestName;
        for (size_t j : members) {
          if (j == i) continue;
          const auto& q = w_.placements[j];
          if (distance(p.position, q.position) < nearest) {
            nearest = distance(p.position, q.position);
            nearestName = q.name;
          }
          for (size_t k : members)
            if (k > j && k != i) span = std::max(span, distance(q.position, w_.placements[k].position));
        }
        if (nearest <= std::max(3 * span, 15.0)) continue;
        sink_.warning(p.location,
                      "placement '" + p.name + "' is " + fmtNumber(std::round(nearest * 10) / 10) +
                          " m from the nearest other placement of room '" + w_.rooms[static_cast<size_t>(p.room)].name +
                          "' ('" + nearestName + "')",
                      "check its coordinates: positions are in metres (250 cm, 2.5 m and 2.5 all mean 2.5 m)");
      }
    }
  }

  void connections() {
    for (const auto* f : in_.files)
      for (const auto& c : f->connections) {
        world::Connection k;
        k.kind = c.kind;
        k.location = c.loc;
        k.from = resolve(c.a, roomIndex_, "room");
        k.to = resolve(c.b, roomIndex_, "room");
        if (k.from >= 0 && k.from == k.to) {
          error(c.b.loc, "a " + c.kind + " must join two different rooms, not '" + c.a.text + "' with itself");
          continue;
        }
        double length = -1;
        if (c.length) {
          if (value(*c.length, Dim::Length, length, "the length of the " + c.kind) && length < 0) {
            error(c.length->loc, "a " + c.kind + "'s length cannot be negative");
            length = -1;
          }
        }
        if (c.at) {
          world::Point p;
          point(*c.at, p, "the " + c.kind);
          k.fromSide = k.toSide = p;
          k.pointGiven = true;
          k.distance = std::max(0.0, length);
        } else if (k.from >= 0 && k.to >= 0) {
          // the closest pair of placements of the two rooms
          double best = std::numeric_limits<double>::infinity();
          for (const auto& a : w_.placements)
            for (const auto& b : w_.placements)
              if (a.room == k.from && b.room == k.to) {
                double d = world::distance(a.position, b.position);
                if (d < best) {
                  best = d;
                  k.fromSide = a.position;
                  k.toSide = b.position;
                }
              }
          if (!std::isfinite(best)) {
            std::string empty = w_.placementsIn(k.from).empty() ? c.a.text : c.b.text;
            error(c.loc, "cannot place this " + c.kind + ": room '" + empty + "' has no placements",
                  "give the " + c.kind + "'s position: " + c.kind + " " + c.a.text + " -- " + c.b.text + " at (x, y)");
            continue;
          }
          k.distance = length >= 0 ? length : best;
        }
        if (k.from >= 0 && k.to >= 0) w_.connections.push_back(k);
      }
  }

  void objects() {
    for (const auto* f : in_.files)
      for (const auto& o : f->objects) {
        world::Object ob;
        ob.name = o.name.text;
        ob.location = o.name.loc;
        ob.kind = o.name.text;
        for (size_t i = 0; i < o.kinds.size(); ++i) {
          if (i > 0) error(o.kinds[i].loc, "object '" + o.name.text + "' is given a kind twice");
          else ob.kind = o.kinds[i].text;
        }
        for (size_t i = 0; i < o.volumes.size(); ++i) {
          if (i > 0) {
            error(o.volumes[i].loc, "object '" + o.name.text + "' is given a volume twice");
            continue;
          }
          double v = 0;
          if (value(o.volumes[i], Dim::Volume, v, "the volume of '" + o.name.text + "'")) {
            if (v <= 0) error(o.volumes[i].loc, "the volume of '" + o.name.text + "' must be positive");
            else ob.volumeLitres = v;
          }
        }
        if (o.volumes.empty())
          sink_.warning(o.name.loc, "object '" + o.name.text + "' has no volume; assuming 1 l",
                        "the sensor sees larger objects better: add e.g. 'volume 0.33 l'");
        std::set<int> where;
        bool unresolved = false;
        for (const auto& n : o.onlyAt) {
          int p = resolve(n, placementIndex_, "placement");
          if (p >= 0) where.insert(p);
          else unresolved = true;
        }
        for (const auto& n : o.onlyIn) {
          int r = resolve(n, roomIndex_, "room");
          if (r < 0) {
            unresolved = true;
            continue;
          }
          for (int p : w_.placementsIn(r)) where.insert(p);
        }
        if (!o.restricted)
          for (size_t p = 0; p < w_.placements.size(); ++p) where.insert(static_cast<int>(p));
        ob.placements.assign(where.begin(), where.end());
        if (ob.placements.empty() && !unresolved && !in_.syntaxErrors)
          error(o.name.loc, "object '" + o.name.text + "' has no possible placement",
                o.restricted ? "the rooms it is restricted to have no placements" : "declare placements in the rooms");
        if (declare(o.name, objectIndex_, objectWhere_, "object", static_cast<int>(w_.objects.size())))
          w_.objects.push_back(ob);
      }
  }

  void robot() {
    std::vector<std::pair<const ast::File*, const std::vector<ast::Setting>*>> blocks;
    const ast::Name* start = nullptr;
    for (const auto* f : in_.files)
      for (const auto& r : f->robots) {
        blocks.push_back({f, &r.settings});
        if (r.name) w_.robot.name = r.name->text;
        if (w_.robot.location.line == 0 || f == in_.main) w_.robot.location = r.loc;
        for (size_t i = 0; i < r.starts.size(); ++i) {
          if (i > 0) error(r.starts[i].loc, "the robot's start is given twice");
          else start = &r.starts[i];
        }
        if (!r.grippers.empty()) w_.robot.hasGripper = true;
        for (size_t i = 1; i < r.grippers.size(); ++i) error(r.grippers[i], "'gripper' is given twice");
      }
    auto s = merge(blocks, {"move cost", "perceive cost", "grasp cost", "place cost", "failed grasp cost", "failed place cost"},
                   "robot");
    auto cost = [&](const char* key, Dim dim, double& out) {
      auto it = s.find(key);
      if (it == s.end()) return;
      double v = 0;
      if (!value(it->second->value, dim, v, std::string("the ") + key)) return;
      if (v < 0) {
        error(it->second->value.loc, std::string("the ") + key + " cannot be negative",
              "costs are written as positive numbers and subtracted");
        return;
      }
      out = v;
    };
    cost("move cost", Dim::PerMetre, w_.robot.moveCostPerMetre);
    cost("perceive cost", Dim::Plain, w_.robot.perceiveCost);
    cost("grasp cost", Dim::Plain, w_.robot.graspCost);
    cost("place cost", Dim::Plain, w_.robot.placeCost);
    cost("failed grasp cost", Dim::Plain, w_.robot.failedGraspCost);
    cost("failed place cost", Dim::Plain, w_.robot.failedPlaceCost);
    if (!w_.robot.hasGripper)
      for (const char* key : {"grasp cost", "place cost", "failed grasp cost", "failed place cost"})
        if (s.count(key)) {
          sink_.warning(s[key]->loc, "grasp/place costs are given but the robot has no gripper",
                        "add 'gripper' to the robot block");
          break;
        }
    w_.robot.startPlacement = 0;
    if (start) {
      int p = resolve(*start, placementIndex_, "placement");
      if (p >= 0) w_.robot.startPlacement = p;
    }
  }

  void sensor() {
    std::vector<std::pair<const ast::File*, const std::vector<ast::Setting>*>> blocks;
    for (const auto* f : in_.files)
      for (const auto& s : f->sensors) {
        blocks.push_back({f, &s.settings});
        w_.sensor.location = s.loc;
      }
    auto s = merge(blocks, {"detection", "falloff", "reference volume", "false positive", "range"}, "sensor");
    // false when the key is given and refused
    auto get = [&](const char* key, Dim dim, double& out, bool positive) {
      auto it = s.find(key);
      if (it == s.end()) return true;
      double v = 0;
      if (!value(it->second->value, dim, v, std::string("the sensor's ") + key)) return false;
      if (v < 0 || (positive && v == 0)) {
        error(it->second->value.loc, std::string("the sensor's ") + key + " must be " + (positive ? "positive" : "non-negative"));
        return false;
      }
      out = v;
      return true;
    };
    get("detection", Dim::Probability, w_.sensor.maxDetection, false);
    get("falloff", Dim::PerMetre, w_.sensor.distanceDecay, false);
    const bool referenceVolumeTaken = get("reference volume", Dim::Volume, w_.sensor.referenceVolume, true);
    get("false positive", Dim::Probability, w_.sensor.falsePositive, false);
    get("range", Dim::Length, w_.sensor.range, false);
    if (w_.sensor.falsePositive >= w_.sensor.maxDetection && s.count("false positive"))
      sink_.warning(s["false positive"]->loc, "the false-positive rate is not below the detection probability",
                    "a 'yes' then carries no information about the object");
    // Objects much smaller than the reference volume are seen at a fraction
    // of the camera's best even at their placement, so a look tells little
    // and the solved policies may never look (with the default 1 l, a 0.3 l
    // mug is seen at most 23 % of the time and 50 ml keys 4 %).
    std::vector<std::string> faint;
    SourceLocation firstFaint;
    double smallest = HUGE_VAL;
    // (not after a refused reference volume: the default would stand in for it)
    for (const auto& o : w_.objects) {
      if (!referenceVolumeTaken) break;
      const double factor = 1 - std::exp(-o.volumeLitres / w_.sensor.referenceVolume);
      if (factor >= 0.5) continue;
      if (faint.empty()) firstFaint = o.location;
      smallest = std::min(smallest, o.volumeLitres);
      faint.push_back("'" + o.name + "' (" + fmtNumber(o.volumeLitres) + " l) at most " +
                      fmtNumber(std::round(100 * w_.sensor.detection(0, o.volumeLitres))) + " %");
    }
    std::string list;
    for (size_t i = 0; i < faint.size() && i < 6; ++i) list += (i ? ", " : "") + faint[i];
    if (faint.size() > 6) list += ", ...";
    if (!faint.empty()) {
      // the volume at which the smallest of them reaches a factor of 1/2
      // (V / ln 2), rounded down to two significant digits
      const double target = smallest / std::log(2.0);
      const double unit = std::pow(10.0, std::floor(std::log10(target)) - 1);
      const double suggested = std::floor(target / unit) * unit;
      sink_.warning(w_.sensor.location.file.empty() ? firstFaint : w_.sensor.location,
                    "the camera finds " + list + " of the time, even looking at " +
                        (faint.size() == 1 ? "its placement: a look tells little about it"
                                           : "their placements: a look tells little about them"),
                    "the volume factor is 1 - exp(-V / reference volume), here " +
                        fmtNumber(w_.sensor.referenceVolume) +
                        " l: give the sensor a reference volume near the objects' sizes, e.g. 'sensor { "
                        "reference volume " +
                        fmtNumber(suggested) +
                        " l }', at which each of them is seen at least half as often as "
                        "the camera's best");
    }
  }

  void partitions() {
    const ast::PartitionsBy* by = nullptr;
    const ast::File* byFile = nullptr;
    for (const auto* f : in_.files)
      for (const auto& p : f->partitionsBy) {
        if (by && byFile == f) error(p.loc, "'partitions by' is given twice", "first given at " + by->loc.str());
        by = &p;
        byFile = f;
      }
    std::vector<const ast::Partition*> explicitParts;
    for (const auto* f : in_.files)
      for (const auto& p : f->partitions) explicitParts.push_back(&p);

    if (by) {
      w_.partitioner = by->partitioner.text;
      w_.partitionerLocation = by->partitioner.loc;
      // the parameters the bundled plugins declare (semap/world/partitioning.hpp)
      static const std::map<std::string, std::vector<ParamSpec>> bundled = {
          {"rooms", {}}, {"whole", {}}, {"cluster", world::clusterParameters()}};
      auto known = bundled.find(w_.partitioner);
      if (known == bundled.end()) {
        std::vector<std::string> names;
        for (auto& [k, v] : bundled) names.push_back(k);
        std::string guess = closestMatch(w_.partitioner, names);
        sink_.warning(by->partitioner.loc,
                      "'" + w_.partitioner + "' is not a bundled partitioner (rooms, cluster, whole); it must be installed as a plugin",
                      guess.empty() ? "" : "did you mean '" + guess + "'?");
      }
      std::map<std::string, ParamValue> values;
      std::map<std::string, SourceLocation> valueLocs;
      bool valid = true;
      for (const auto& param : by->params) {
        if (w_.partitionerParameters.count(param.name.text)) {
          error(param.name.loc, "parameter '" + param.name.text + "' is given twice");
          valid = false;
          continue;
        }
        if (known != bundled.end()) {
          std::vector<std::string> declared;
          for (const auto& spec : known->second) declared.push_back(spec.name);
          auto spec = std::find_if(known->second.begin(), known->second.end(),
                                   [&](const ParamSpec& x) { return x.name == param.name.text; });
          if (spec == known->second.end()) {
            std::string hint = declared.empty() ? "partitioner '" + w_.partitioner + "' takes no parameters"
                                                : didYouMean(param.name.text, declared);
            if (hint.empty()) hint = "its parameters: " + join(declared);
            error(param.name.loc, "partitioner '" + w_.partitioner + "' has no parameter '" + param.name.text + "'",
                  hint);
            valid = false;
            continue;
          }
          // the value as the plugin will read it: type, range, choices
          ParamValue v;
          if (auto problem = parseParam(*spec, param.value, v)) {
            error(param.valueLoc, "partitioner '" + w_.partitioner + "': " + *problem, spec->help);
            valid = false;
          } else {
            values[param.name.text] = v;
            valueLocs[param.name.text] = param.valueLoc;
          }
        }
        w_.partitionerParameters[param.name.text] = param.value;
      }
      if (valid && w_.partitioner == "cluster") {
        world::ClusterOptions o;
        if (values.count("max_placements")) o.maxPlacements = static_cast<int>(std::get<int64_t>(values["max_placements"]));
        if (values.count("max_states")) o.maxStates = std::get<int64_t>(values["max_states"]);
        if (values.count("max_link_distance")) o.maxLinkDistance = std::get<double>(values["max_link_distance"]);
        if (values.count("linkage")) o.linkage = std::get<std::string>(values["linkage"]);
        if (auto problem = world::checkClusterOptions(w_, o))
          error(valueLocs.count(problem->parameter) ? valueLocs[problem->parameter] : by->partitioner.loc,
                "partitioner 'cluster': " + problem->message, "a partition holds at least one placement");
        else
          cluster_ = o;
      }
      if (!explicitParts.empty())
        error(explicitParts.front()->name.loc, "explicit partitions and 'partitions by " + w_.partitioner + "' cannot both be given",
              "remove one of them ('partitions by' is at " + by->loc.str() + ")");
    }
    if (explicitParts.empty()) return;

    std::map<std::string, int> partIndex;
    std::map<std::string, SourceLocation> partWhere;
    std::vector<int> owner(w_.placements.size(), -1);
    for (const auto* p : explicitParts) {
      world::Partition part;
      part.name = p->name.text;
      part.location = p->name.loc;
      if (p->placements.empty()) error(p->name.loc, "partition '" + p->name.text + "' is empty");
      for (const auto& n : p->placements) {
        int q = placementIndex_.count(n.text) ? placementIndex_[n.text] : -1;
        if (q < 0) {
          if (roomIndex_.count(n.text)) {
            error(n.loc, "'" + n.text + "' is a room; a partition lists placements",
                  "its placements: " + joinQuoted(names(w_.placementsIn(roomIndex_[n.text]))));
          } else {
            resolve(n, placementIndex_, "placement");
          }
          continue;
        }
        if (owner[q] >= 0) {
          // owner[q] is this partition's index (not yet in w_.partitions) when it lists q twice
          if (owner[q] == static_cast<int>(w_.partitions.size()))
            error(n.loc, "placement '" + n.text + "' is listed twice in partition '" + p->name.text + "'",
                  "remove one of them");
          else
            error(n.loc,
                  "placement '" + n.text + "' is in two partitions: '" + w_.partitions[owner[q]].name + "' and '" +
                      p->name.text + "'",
                  "a placement belongs to exactly one partition");
          continue;
        }
        owner[q] = static_cast<int>(w_.partitions.size());
        part.placements.push_back(q);
      }
      if (declare(p->name, partIndex, partWhere, "partition", static_cast<int>(w_.partitions.size())))
        w_.partitions.push_back(part);
      else
        for (auto& o : owner)
          if (o == static_cast<int>(w_.partitions.size())) o = -1;
    }
    std::vector<std::string> partNames;
    for (const auto& p : w_.partitions) partNames.push_back(p.name);
    for (size_t q = 0; q < owner.size(); ++q)
      if (owner[q] < 0 && !in_.syntaxErrors)
        error(w_.placements[q].location, "placement '" + w_.placements[q].name + "' is in no partition",
              "add it to one of " + joinQuoted(partNames));
  }

  std::vector<std::string> names(const std::vector<int>& placements) const {
    std::vector<std::string> out;
    for (int p : placements) out.push_back(w_.placements[p].name);
    return out;
  }

  void belief() {
    std::vector<std::pair<const ast::File*, const std::vector<ast::Setting>*>> blocks;
    const ast::Name* initial = nullptr;
    const ast::File* initialFile = nullptr;
    for (const auto* f : in_.files)
      for (const auto& b : f->beliefs) {
        blocks.push_back({f, &b.settings});
        for (const auto& i : b.initial) {
          if (i.text != "uniform" && i.text != "priors")
            error(i.loc, "unknown initial belief '" + i.text + "'", didYouMean(i.text, {"uniform", "priors"}).empty()
                                                                    ? "write 'initial uniform' or give 'prior' lines"
                                                                    : didYouMean(i.text, {"uniform", "priors"}));
          initial = &i;
          initialFile = f;
        }
      }
    auto s = merge(blocks, {"decay"}, "belief");
    if (s.count("decay")) {
      double v = 0;
      if (value(s["decay"]->value, Dim::PerStep, v, "the belief decay rate")) {
        if (v < 0) error(s["decay"]->value.loc, "the belief decay rate cannot be negative");
        else w_.belief.decayRate = v;
      }
    }
    // Priors: a later file's prior for an object replaces an earlier one.
    // 'initial uniform' is a setting like the others: it overrides the priors
    // of the files before its own (the imported ones), and a later file's
    // priors override it for their objects; in its own file it contradicts
    // them.
    std::map<int, std::pair<const ast::Prior*, const ast::File*>> priors;
    const bool uniform = initial && initial->text == "uniform";
    bool beforeInitial = uniform;  // in the files read before initialFile
    for (const auto* f : in_.files) {
      if (f == initialFile) beforeInitial = false;
      for (const auto& b : f->beliefs)
        for (const auto& pr : b.priors) {
          int o = resolve(pr.object, objectIndex_, "object");
          if (o < 0 || beforeInitial) continue;  // beforeInitial: overridden by the later 'initial uniform'
          auto it = priors.find(o);
          if (it != priors.end() && it->second.second == f) {
            error(pr.object.loc, "the prior of '" + pr.object.text + "' is given twice",
                  "first given at " + it->second.first->object.loc.str());
            continue;
          }
          priors[o] = {&pr, f};
        }
    }
    for (const auto& [o, entry] : priors)
      if (uniform && entry.second == initialFile) {
        error(initial->loc, "'initial uniform' contradicts the priors given in the same file",
              "remove 'initial uniform' or the 'prior' lines (a prior in an importing file overrides an imported "
              "'initial uniform')");
        break;
      }
    for (auto& [o, entry] : priors) {
      const ast::Prior& pr = *entry.first;
      world::Object& ob = w_.objects[o];
      std::vector<double> p(ob.placements.size(), -1.0);
      double sum = 0;
      bool ok = true;
      for (const auto& [n, q] : pr.entries) {
        int pl = resolve(n, placementIndex_, "placement");
        if (pl < 0) {
          ok = false;
          continue;
        }
        auto pos = std::find(ob.placements.begin(), ob.placements.end(), pl);
        if (pos == ob.placements.end()) {
          error(n.loc, "'" + ob.name + "' cannot be at '" + n.text + "'", "its placements: " + joinQuoted(names(ob.placements)));
          ok = false;
          continue;
        }
        size_t k = static_cast<size_t>(pos - ob.placements.begin());
        if (p[k] >= 0) {
          error(n.loc, "'" + n.text + "' appears twice in the prior of '" + ob.name + "'");
          ok = false;
          continue;
        }
        double v = 0;
        if (!value(q, Dim::Probability, v, "the prior of '" + ob.name + "' at '" + n.text + "'")) {
          ok = false;
          continue;
        }
        p[k] = v;
        sum += v;
      }
      if (!ok) continue;
      size_t unlisted = static_cast<size_t>(std::count(p.begin(), p.end(), -1.0));
      if (sum > 1 + 1e-9) {
        error(pr.object.loc, "the prior of '" + ob.name + "' sums to " + fmtNumber(sum) + ", more than 1");
        continue;
      }
      if (unlisted == 0 && std::abs(sum - 1) > 1e-6) {
        error(pr.object.loc, "the prior of '" + ob.name + "' sums to " + fmtNumber(sum) + ", not 1",
              "list fewer placements (the rest share what is left) or correct the numbers");
        continue;
      }
      for (auto& x : p)
        if (x < 0) x = (1 - sum) / static_cast<double>(unlisted);
      double total = 0;
      for (double x : p) total += x;
      if (total <= 0) {
        error(pr.object.loc, "the prior of '" + ob.name + "' is zero everywhere");
        continue;
      }
      for (auto& x : p) x /= total;
      ob.prior = p;
    }
  }

  void objective() {
    const ast::Objective* obj = nullptr;
    const ast::File* objFile = nullptr;
    for (const auto* f : in_.files)
      for (const auto& o : f->objectives) {
        if (obj && objFile == f) error(o.loc, "the objective is given twice", "first given at " + obj->loc.str());
        obj = &o;
        objFile = f;
      }
    if (!obj) return;
    w_.objective.location = obj->loc;
    std::vector<std::pair<const ast::File*, const std::vector<ast::Setting>*>> blocks{{objFile, &obj->settings}};
    std::vector<std::string> allowed{"threshold", "commit reward"};
    if (obj->task) allowed.push_back("reward");
    auto s = merge(blocks, allowed, obj->task ? "task objective" : "information-gain objective");
    if (obj->task)
      for (const char* key : {"threshold", "commit reward"})
        if (s.count(key))
          sink_.warning(s[key]->loc, std::string("'") + key + "' has no effect in a task objective",
                        "a task's POMDPs have no information rewards (commits): only 'reward' and the costs count");
    if (s.count("threshold")) {
      double beta = 0;
      if (value(s["threshold"]->value, Dim::Probability, beta, "the commit threshold beta")) {
        if (beta <= 0 || beta >= 1)
          error(s["threshold"]->value.loc, "the commit threshold beta must lie strictly between 0 and 1",
                "the paper uses 0.9");
        else w_.objective.beta = beta;
      }
    }
    auto positive = [&](const char* key, double& out) {
      if (!s.count(key)) return;
      double v = 0;
      if (!value(s[key]->value, Dim::Plain, v, std::string("the ") + key)) return;
      if (v <= 0) error(s[key]->value.loc, std::string("the ") + key + " must be positive");
      else out = v;
    };
    positive("commit reward", w_.objective.commitReward);
    if (!obj->task) {
      w_.objective.kind = world::Objective::Kind::InformationGain;
      return;
    }
    w_.objective.kind = world::Objective::Kind::Task;
    positive("reward", w_.objective.taskReward);
    w_.objective.carried = resolve(obj->carried, objectIndex_, "object");
    w_.objective.target = resolve(obj->target, objectIndex_, "object");
    w_.objective.relation = obj->relation.text;
    if (obj->relation.text != "next_to")
      error(obj->relation.loc, "unknown task relation '" + obj->relation.text + "'",
            didYouMean(obj->relation.text, {"next_to"}).empty() ? "the relation a task can ask for is 'next_to'"
                                                                : didYouMean(obj->relation.text, {"next_to"}));
    if (w_.objective.carried >= 0 && w_.objective.carried == w_.objective.target)
      error(obj->target.loc, "the task carries '" + obj->carried.text + "' next to itself");
    if (w_.objective.carried >= 0 && w_.objective.target >= 0 && w_.objective.carried != w_.objective.target) {
      // placing puts the carried object at the target's placement, which its
      // own placements ('only at'/'only in') must allow
      const auto& carried = w_.objects[static_cast<size_t>(w_.objective.carried)].placements;
      const auto& target = w_.objects[static_cast<size_t>(w_.objective.target)].placements;
      const bool meet = std::any_of(target.begin(), target.end(), [&](int q) {
        return std::find(carried.begin(), carried.end(), q) != carried.end();
      });
      if (!carried.empty() && !target.empty() && !meet)
        error(obj->target.loc,
              "the task can never be done: '" + obj->carried.text + "' may be at none of the placements of '" +
                  obj->target.text + "'",
              "'" + obj->carried.text + "' may be at " + joinQuoted(names(carried)) + ", '" + obj->target.text +
                  "' at " + joinQuoted(names(target)) + "; widen the 'only at'/'only in' of one of them");
    }
    if (!w_.robot.hasGripper)
      error(obj->loc, "a carry task needs a robot with a gripper", "add 'gripper' to the robot block");
  }

  void discount() {
    const ast::Quantity* d = nullptr;
    const ast::File* dFile = nullptr;
    for (const auto* f : in_.files)
      for (const auto& q : f->discounts) {
        if (d && dFile == f) error(q.loc, "the discount is given twice", "first given at " + d->loc.str());
        d = &q;
        dFile = f;
      }
    if (!d) return;
    double v = 0;
    if (!value(*d, Dim::Plain, v, "the discount")) return;
    if (v <= 0 || v >= 1) error(d->loc, "the discount must lie strictly between 0 and 1", "e.g. 'discount 0.95'");
    else w_.discount = v;
  }

  void knowledge() {
    std::optional<logic::Program> program;  // one for every block, as the compiler reads them
    for (const auto* f : in_.files)
      for (const auto& k : f->knowledge) {
        // a light check: the clauses (comments and strings aside) must end with '.'
        std::string code;
        bool inComment = false, inString = false;
        int line = k.loc.line, col = k.loc.column;
        int lastLine = line, lastCol = col;
        for (char c : k.text) {
          if (inComment) {
            if (c == '\n') inComment = false;
          } else if (inString) {
            if (c == '"' || c == '\'') inString = false;
          } else if (c == '%') {
            inComment = true;
          } else if (c == '"' || c == '\'') {
            inString = true;
          }
          if (!inComment && !std::isspace(static_cast<unsigned char>(c))) {
            code += c;
            lastLine = line;
            lastCol = col;
          }
          if (c == '\n') {
            ++line;
            col = 1;
          } else {
            ++col;
          }
        }
        const bool unterminated = !code.empty() && code.back() != '.';
        if (unterminated)
          error({k.loc.file, lastLine, lastCol, 1}, "the last ProbLog clause of this knowledge block does not end with '.'",
                "end every clause with a full stop");
        // read by the logic engine as the compiler will (logic_bridge.cpp), so that what it
        // refuses (a syntax error, a probability nan or outside [0, 1]) is refused here, at its
        // place; an unterminated last clause is read as if it ended, so the rest is checked too
        std::string padded(static_cast<size_t>(std::max(0, k.loc.line - 1)), '\n');
        padded.append(static_cast<size_t>(std::max(0, k.loc.column - 1)), ' ');
        padded += k.text;
        if (unterminated) padded += "\n.";
        if (!program) program.emplace();
        program->loadString(padded, sink_, k.loc.file);
        w_.knowledge.push_back({k.text, k.loc});
      }
    // The compiler writes these predicates itself (compile/problog_text.cpp,
    // docs/compiler.md; keep the two lists together): a clause
    // for one of them would change the belief, the sensor law or the world
    // behind the compiler's back (at/2 beside the belief's own facts summed
    // an object's marginals past 1). Using them in a body is what they are for.
    static const std::vector<std::pair<const char*, unsigned>> reserved{{"at", 2},
                                                                        {"detected", 3},
                                                                        {"perception", 2},
                                                                        {"detection", 4},
                                                                        {"object", 3},
                                                                        {"placement", 2},
                                                                        {"position", 3},
                                                                        {"room", 1},
                                                                        {"connected", 3},
                                                                        {"distance", 3},
                                                                        {"sensor_max_detection", 1},
                                                                        {"sensor_distance_decay", 1},
                                                                        {"sensor_range", 1},
                                                                        {"sensor_reference_volume", 1},
                                                                        {"sensor_false_positive", 1}};
    if (program)
      for (const auto& [name, arity] : reserved)
        if (auto at = program->definition(name, arity))
          error(*at,
                "a knowledge clause defines " + std::string(name) + "/" + std::to_string(arity) +
                    ", which the compiler writes from the world (the belief, the camera, the map)",
                "use it in a clause body, or give your predicate another name; priors go in the belief block");
    // Evidence on them is the same change by conditioning: the compiler adds
    // the robot's observations as evidence, and a block's own would hold at
    // every global update (evidence(at(keys, shelf), true) put the belief of
    // the keys' true place to 0).
    if (program)
      for (const auto& m : program->mentions()) {
        if (m.directive != "evidence") continue;
        for (const auto& [name, arity] : reserved)
          if (m.name == name && m.arity == arity)
            error(m.location,
                  "a knowledge clause gives evidence on " + m.name + "/" + std::to_string(m.arity) +
                      ", which the compiler writes from the world; it would hold at every global update, behind "
                      "the belief's back",
                  m.name == "at" ? "a prior goes in the belief block; an object that can only be in some places "
                                   "says so with 'only at'/'only in'"
                                 : "the robot's observations are the evidence the compiler adds; give evidence on "
                                   "your own predicates only");
      }
  }

  /// The compiler builds one POMDP per partition, observing the objects that
  /// may be there: a world without objects, or a partition that no object may
  /// be in, cannot be compiled.
  void objectsToFind() {
    if (w_.objects.empty()) {
      const ast::File& main = *in_.main;
      SourceLocation loc = main.worldNames.empty() ? SourceLocation{main.path, 0, 0, 1} : main.worldNames[0].loc;
      error(loc, "world '" + w_.name + "' has no objects: there is nothing to look for",
            "declare at least one, e.g. 'object mug kind mug volume 0.3 l'");
      return;
    }
    if (sink_.hasErrors()) return;  // the partitions may not be known
    if (options_.partitionsReplaced) return;  // the run configuration's partitioner makes them
    std::vector<world::Partition> parts = w_.partitions;
    if (parts.empty() && w_.partitioner == "rooms") {
      parts = world::partitionByRooms(w_);
      for (auto& p : parts)
        if (roomIndex_.count(p.name)) p.location = w_.rooms[roomIndex_[p.name]].location;
    } else if (parts.empty() && w_.partitioner == "cluster" && cluster_) {
      parts = world::partitionByClusters(w_, *cluster_);
      for (auto& p : parts) p.location = w_.partitionerLocation;
    }
    for (const auto& p : parts) {
      if (!world::mayHoldAnObject(w_, p))
        error(p.location, "no object may be in partition '" + p.name + "' (" +
                              joinQuoted(names(p.placements)) + "): its POMDP would observe nothing",
              "let an object be there (its 'only at'/'only in'), or put these placements in another partition");
      else if (const auto why = world::tooManyStates(w_, p, pomdp::kMaxFlatStates))
        error(p.location, *why, "");
    }
  }

  void scenarios() {
    std::map<std::string, int> index;
    std::map<std::string, SourceLocation> where;
    for (const auto* f : in_.files)
      for (const auto& sc : f->scenarios) {
        world::Scenario s;
        s.name = sc.name.text;
        s.location = sc.name.loc;
        std::vector<std::pair<const ast::File*, const std::vector<ast::Setting>*>> blocks{{f, &sc.settings}};
        auto set = merge(blocks, {"steps", "seed", "error factor"}, "scenario");
        if (set.count("steps")) {
          double v = 0;
          if (value(set["steps"]->value, Dim::Count, v, "the run length")) {
            if (v < 1) error(set["steps"]->value.loc, "a run needs at least one step");
            else if (v > kMaxSteps)
              error(set["steps"]->value.loc,
                    "a run of more than " + std::to_string(kMaxSteps) + " steps is not supported");
            else s.steps = static_cast<int>(v);
            if (v >= 1e7 && v <= kMaxSteps) {
              // the trace (every step's belief of every object) is kept until the run ends
              double perStep = 400;  // measured: about 0.6 KB a step with 2 objects of 3 placements
              for (const auto& o : w_.objects) perStep += 64 + 8.0 * static_cast<double>(o.placements.size());
              sink_.warning(set["steps"]->value.loc,
                            "a run of " + std::to_string(static_cast<long long>(v)) + " steps keeps every step in memory until it ends: about " +
                                fmtNumber(std::round(v * perStep / 1e8) / 10) + " GB here",
                            "give fewer steps, or split the run into runs of their own (a resumed run keeps "
                            "the whole trace too)");
            }
          }
        }
        if (set.count("seed")) {
          double v = 0;
          if (value(set["seed"]->value, Dim::Count, v, "the seed")) {
            s.seed = static_cast<uint64_t>(v);
            s.seedGiven = true;
          }
        }
        if (set.count("error factor")) {
          double v = 0;
          if (value(set["error factor"]->value, Dim::Plain, v, "the sensor error factor E")) {
            if (v < 0) error(set["error factor"]->value.loc, "the sensor error factor E cannot be negative");
            else s.sensorErrorFactor = v;
          }
        }
        // true initial placements
        s.initialPlacement.assign(w_.objects.size(), -1);
        std::vector<SourceLocation> givenAt(w_.objects.size());
        std::vector<bool> mentioned(w_.objects.size(), false);
        for (const auto& line : sc.initially)
          for (const auto& l : line) {
            int o = resolve(l.object, objectIndex_, "object");
            if (o >= 0) mentioned[o] = true;
            int p = resolve(l.placement, placementIndex_, "placement");
            if (o < 0 || p < 0) continue;
            if (s.initialPlacement[o] >= 0) {
              error(l.object.loc, "scenario '" + s.name + "' places '" + l.object.text + "' twice",
                    "first placed at " + givenAt[o].str());
              continue;
            }
            if (!allows(o, p, l.placement)) continue;
            s.initialPlacement[o] = p;
            givenAt[o] = l.object.loc;
          }
        for (size_t o = 0; o < w_.objects.size(); ++o)
          if (s.initialPlacement[o] < 0 && !in_.syntaxErrors && !mentioned[o])
            error(sc.name.loc, "scenario '" + s.name + "' does not say where '" + w_.objects[o].name + "' is at step 0",
                  "add: initially " + w_.objects[o].name + " at <placement>");
        // human moves, in order of steps
        int lastStep = -1;
        SourceLocation lastLoc;
        for (const auto& m : sc.moves) {
          double v = 0;
          if (!value(m.step, Dim::Count, v, "the step")) continue;
          if (v > kMaxSteps) {
            error(m.step.loc, "step " + m.step.text + " is beyond any run (at most " + std::to_string(kMaxSteps) + ")");
            continue;
          }
          int step = static_cast<int>(v);
          if (step <= lastStep) {
            error(m.step.loc,
                  step == lastStep ? "step " + std::to_string(step) + " is given twice in scenario '" + s.name + "'"
                                   : "scenario steps out of order: step " + std::to_string(step) + " comes after step " +
                                         std::to_string(lastStep),
                  step == lastStep ? "list all moves of one step on one line, separated by ','"
                                   : "write the 'at step' lines in increasing order (step " + std::to_string(lastStep) +
                                         " is at " + lastLoc.str() + ")");
            continue;
          }
          if (step > s.steps) {  // "from step N on": the last step may be N
            error(m.step.loc, "step " + std::to_string(step) + " is after the end of the run (" + std::to_string(s.steps) + " steps)",
                  set.count("steps") ? "" : "the run length defaults to 200 steps; give 'steps N'");
            continue;
          }
          lastStep = step;
          lastLoc = m.step.loc;
          std::set<int> movedHere;
          for (const auto& l : m.moves) {
            int o = resolve(l.object, objectIndex_, "object");
            int p = resolve(l.placement, placementIndex_, "placement");
            if (o < 0 || p < 0) continue;
            if (!movedHere.insert(o).second) {
              error(l.object.loc, "'" + l.object.text + "' is moved twice at step " + std::to_string(step));
              continue;
            }
            if (!allows(o, p, l.placement)) continue;
            if (s.placementAt(o, step) == p)
              sink_.warning(l.placement.loc, "'" + l.object.text + "' is already at '" + l.placement.text + "' at step " +
                                                 std::to_string(step));
            s.moves.push_back({step, o, p, l.object.loc});
          }
        }
        if (declare(sc.name, index, where, "scenario", static_cast<int>(w_.scenarios.size())))
          w_.scenarios.push_back(s);
      }
    // selection
    if (!options_.scenario.empty()) {
      auto it = index.find(options_.scenario);
      if (it == index.end()) {
        std::vector<std::string> names;
        for (auto& [k, v] : index) names.push_back(k);
        error({in_.main->path, 0, 0, 1}, "no scenario '" + options_.scenario + "' in this world",
              names.empty() ? "the world declares no scenario" : "its scenarios: " + joinQuoted(names));
      } else {
        w_.scenario = w_.scenarios[it->second];
      }
    } else if (!w_.scenarios.empty()) {
      w_.scenario = w_.scenarios.front();
    }
    if (w_.scenario && options_.sensorErrorFactor) {
      if (*options_.sensorErrorFactor < 0)
        error({in_.main->path, 0, 0, 1}, "the sensor error factor E cannot be negative");
      else w_.scenario->sensorErrorFactor = *options_.sensorErrorFactor;
    }
  }

  /// Whether object o may be at placement p; reports when not.
  bool allows(int o, int p, const ast::Name& at) {
    const auto& ob = w_.objects[o];
    if (std::find(ob.placements.begin(), ob.placements.end(), p) != ob.placements.end()) return true;
    error(at.loc, "'" + ob.name + "' cannot be at '" + at.text + "'", "its placements: " + joinQuoted(names(ob.placements)));
    return false;
  }

  void reachability() {
    if (w_.rooms.empty()) return;
    int startRoom = 0;
    if (w_.robot.startPlacement >= 0 && static_cast<size_t>(w_.robot.startPlacement) < w_.placements.size() &&
        w_.placements[w_.robot.startPlacement].room >= 0)
      startRoom = w_.placements[w_.robot.startPlacement].room;
    std::vector<bool> seen(w_.rooms.size(), false);
    std::vector<int> queue{startRoom};
    seen[startRoom] = true;
    for (size_t i = 0; i < queue.size(); ++i)
      for (const auto& c : w_.connections) {
        int next = c.from == queue[i] ? c.to : (c.to == queue[i] ? c.from : -1);
        if (next >= 0 && !seen[next]) {
          seen[next] = true;
          queue.push_back(next);
        }
      }
    std::vector<std::string> reached;
    for (size_t r = 0; r < seen.size(); ++r)
      if (seen[r]) reached.push_back(w_.rooms[r].name);
    for (size_t r = 0; r < seen.size(); ++r)
      if (!seen[r])
        error(w_.rooms[r].location,
              "room '" + w_.rooms[r].name + "' cannot be reached: no door or passage leads to it from '" +
                  w_.rooms[startRoom].name + "', where the robot starts",
              "connect it, e.g. 'door " + reached.back() + " -- " + w_.rooms[r].name + " at (x, y)'");
  }

  const CheckInput& in_;
  DiagnosticSink& sink_;
  const LoadOptions& options_;
  WorldModel w_;
  std::optional<world::ClusterOptions> cluster_;  ///< the cluster options, when valid
  std::set<std::string> broken_;
  std::map<std::string, int> roomIndex_, placementIndex_, objectIndex_;
  std::map<std::string, SourceLocation> roomWhere_, placementWhere_, objectWhere_;
};

}  // namespace

world::WorldModel check(const CheckInput& input, DiagnosticSink& sink, const LoadOptions& options) {
  return Checker(input, sink, options).run();
}

}  // namespace semap::dsl
