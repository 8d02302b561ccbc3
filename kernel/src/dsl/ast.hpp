#pragma once
// The world DSL's abstract syntax tree: what the parser makes of one file,
// before any name is resolved or any value checked. Private to the DSL module.

#include <optional>
#include <string>
#include <vector>

#include "semap/core/diagnostics.hpp"

namespace semap::dsl::ast {

/// A name as written, with where it was written.
struct Name {
  std::string text;
  SourceLocation loc;
};

/// A number and its unit as written ("" = none; "per step", "per m", "%", "l", ...).
struct Quantity {
  double value = 0;
  std::string text;  ///< the number as written
  std::string unit;
  SourceLocation loc;      ///< the number
  SourceLocation unitLoc;  ///< the unit (== loc when there is none)
};

struct Point {
  Quantity x, y;
  SourceLocation loc;
};

/// `key value` inside a block: "move cost", "false positive", "steps", ...
struct Setting {
  std::string key;
  Quantity value;
  SourceLocation loc;  ///< the key
};

struct Import {
  std::string path;
  SourceLocation loc;
};

struct Room {
  Name name;
};

struct Placement {
  Name name;
  Name room;
  Point at;
};

struct Connection {
  std::string kind;  ///< "door" or "passage"
  Name a, b;
  std::optional<Point> at;
  std::optional<Quantity> length;
  SourceLocation loc;
};

struct Object {
  Name name;
  std::vector<Name> kinds;              ///< `kind x` (more than one is an error)
  std::vector<Quantity> volumes;
  std::vector<Name> onlyAt;             ///< placements
  std::vector<Name> onlyIn;             ///< rooms
  bool restricted = false;
};

struct Robot {
  std::optional<Name> name;
  std::vector<Name> starts;
  std::vector<SourceLocation> grippers;
  std::vector<Setting> settings;
  SourceLocation loc;
};

struct Sensor {
  std::vector<Setting> settings;
  SourceLocation loc;
};

struct Param {
  Name name;
  std::string value;
  SourceLocation valueLoc;
};

struct PartitionsBy {
  Name partitioner;
  std::vector<Param> params;
  SourceLocation loc;
};

struct Partition {
  Name name;
  std::vector<Name> placements;
};

struct Prior {
  Name object;
  std::vector<std::pair<Name, Quantity>> entries;
};

struct Belief {
  std::vector<Name> initial;
  std::vector<Prior> priors;
  std::vector<Setting> settings;
  SourceLocation loc;
};

struct Objective {
  bool task = false;
  Name carried, relation, target;  ///< task only
  std::vector<Setting> settings;
  SourceLocation loc;
};

struct Knowledge {
  std::string text;     ///< between the braces, verbatim
  SourceLocation loc;   ///< of the first character of `text`
};

struct Locate {
  Name object;
  Name placement;
};

struct Scenario {
  struct Moves {
    Quantity step;
    std::vector<Locate> moves;
    SourceLocation loc;
  };
  Name name;
  std::vector<std::vector<Locate>> initially;  ///< one list per `initially` line
  std::vector<Moves> moves;
  std::vector<Setting> settings;
};

/// One parsed file, statements grouped by kind, each kind in source order.
struct File {
  std::string path;
  std::vector<Name> worldNames;
  std::vector<Import> imports;
  std::vector<Room> rooms;
  std::vector<Placement> placements;
  std::vector<Connection> connections;
  std::vector<Object> objects;
  std::vector<Robot> robots;
  std::vector<Sensor> sensors;
  std::vector<PartitionsBy> partitionsBy;
  std::vector<Partition> partitions;
  std::vector<Belief> beliefs;
  std::vector<Objective> objectives;
  std::vector<Quantity> discounts;
  std::vector<Knowledge> knowledge;
  std::vector<Scenario> scenarios;
  bool syntaxErrors = false;
};

/// Parses `source` into a File; syntax errors go to `sink`. Statements that
/// contain a syntax error are left out (their declared name, if readable, is
/// kept in `brokenNames` so no "unknown name" follows from them).
struct ParseResult {
  File file;
  std::vector<std::string> brokenNames;
};
ParseResult parse(const SourceBuffer& source, DiagnosticSink& sink);

}  // namespace semap::dsl::ast
