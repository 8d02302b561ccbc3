#pragma once
/// @file The checked world model: what the DSL produces and everything after
/// it (compiler, partitioners, coordinator, simulator) reads. Indices refer
/// into the vectors of WorldModel; names are the user's. Units: metres,
/// litres, steps.

#include <limits>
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

/// A door or passage between two rooms, with a travel distance in metres
/// (given, or derived from the rooms' placements' positions).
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

/// The robot: start, costs, gripper.
struct Robot {
  std::string name = "robot";
  int startPlacement = 0;
  double moveCostPerMetre = 0.1;
  double perceiveCost = 0.1;
  bool hasGripper = false;
  double graspCost = 0.1;
  double placeCost = 0.1;
  SourceLocation location;
};

/// The camera model: p(yes | object at placement q, robot at placement r) =
/// detection(d(r,q), volume) when the object is there, else falsePositive.
/// detection = clamp(maxDetection * exp(-distanceDecay * d) * volumeFactor),
/// volumeFactor = 1 - exp(-volumeLitres / referenceVolume).
/// The DSL module documents and may refine this law; the compiler emits it
/// as ProbLog rules and reads the probabilities back by inference.
struct SensorModel {
  double maxDetection = 0.9;
  double distanceDecay = 0.5;     ///< per metre
  double referenceVolume = 1.0;   ///< litres
  double falsePositive = 0.05;
  double range = 3.0;             ///< metres: beyond it nothing is detected except false positives
  SourceLocation location;
};

/// A group of placements solved as one POMDP.
struct Partition {
  std::string name;
  std::vector<int> placements;
  SourceLocation location;  ///< where it was declared, if explicit
};

/// Belief dynamics of the knowledge layer.
struct BeliefSettings {
  double decayRate = 0.01;  ///< lambda of Eq. 10, per step
};

/// What the robot is for: Algorithm 1 picks argmin V (information gain) or argmax V (task).
struct Objective {
  enum class Kind { InformationGain, Task };
  Kind kind = Kind::InformationGain;
  double beta = 0.9;        ///< commit threshold; R_i = beta/(1-beta) R_c
  double commitReward = 1;  ///< R_c
  /// Task: bring `carried` next to (onto the placement of) `target`.
  int carried = -1;
  int target = -1;
  double taskReward = 10;
  SourceLocation location;
};

/// A ProbLog clause written inline in the world file, passed to the program.
struct KnowledgeClause {
  std::string text;
  SourceLocation location;
};

/// The true world of a simulated run.
struct Scenario {
  struct Move {
    int step = 0;       ///< from this step on...
    int object = -1;    ///< ...this object...
    int placement = -1; ///< ...is here
    SourceLocation location;
  };
  std::string name;
  std::vector<int> initialPlacement;  ///< per object, its true placement at step 0
  std::vector<Move> moves;            ///< sorted by step
  int steps = 200;                    ///< run length in steps
  uint64_t seed = 1;
  double sensorErrorFactor = 1.0;     ///< E: true false-positive/negative rates are E times the modelled ones
  SourceLocation location;
};

/// Everything the DSL describes.
struct WorldModel {
  std::string name;
  std::vector<Room> rooms;
  std::vector<Placement> placements;
  std::vector<Connection> connections;
  std::vector<Object> objects;
  Robot robot;
  SensorModel sensor;
  std::vector<Partition> partitions;  ///< explicit partitions, if the file gives them
  std::string partitioner = "rooms";  ///< plugin to use when no explicit partitions
  BeliefSettings belief;
  Objective objective;
  std::vector<KnowledgeClause> knowledge;
  std::optional<Scenario> scenario;
  double discount = 0.95;

  int findRoom(const std::string& name) const;
  int findPlacement(const std::string& name) const;
  int findObject(const std::string& name) const;
  /// Shortest travel distance between two placements (straight line within a
  /// room; through connections between rooms). Infinity if unreachable.
  double travelDistance(int fromPlacement, int toPlacement) const;
};

}  // namespace semap::world
