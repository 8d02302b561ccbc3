#pragma once
/// @file The checked world model: what the DSL produces and everything after
/// it (compiler, partitioners, coordinator, simulator) reads. Indices refer
/// into the vectors of WorldModel; names are the user's.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "semap/core/diagnostics.hpp"

namespace semap::world {

struct Point {
  double x = 0;
  double y = 0;
};
double distance(const Point& a, const Point& b);

struct Room {
  std::string name;
  SourceLocation location;
};

/// A piece of furniture where objects can be, and the waypoint the robot
/// stands at to look at it.
struct Placement {
  std::string name;
  int room = -1;
  Point position;
  SourceLocation location;
};

/// A door or passage between two rooms, with a travel distance in metres.
struct Connection {
  int from = -1;
  int to = -1;
  double distance = 0;
  SourceLocation location;
};

struct Object {
  std::string name;
  std::string kind;
  double volumeLitres = 1.0;
  std::vector<int> placements;  ///< where it may be (all placements by default)
  std::vector<double> prior;    ///< over `placements`; empty = uniform
  SourceLocation location;
};

/// A group of placements solved as one POMDP.
struct Partition {
  std::string name;
  std::vector<int> placements;
  SourceLocation location;  ///< where it was declared, if explicit
};

/// Everything the DSL describes. The DSL module owns the full definition; the
/// fields above are the part the partitioner interface relies on.
struct WorldModel {
  std::string name;
  std::vector<Room> rooms;
  std::vector<Placement> placements;
  std::vector<Connection> connections;
  std::vector<Object> objects;
  std::vector<Partition> partitions;  ///< explicit partitions, if the file gives them

  int findRoom(const std::string& name) const;
  int findPlacement(const std::string& name) const;
  int findObject(const std::string& name) const;
  /// Shortest travel distance between two placements (through connections
  /// between rooms; straight line within a room). Infinity if unreachable.
  double travelDistance(int fromPlacement, int toPlacement) const;
};

}  // namespace semap::world
