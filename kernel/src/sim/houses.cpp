// World models written in code (see houses.hpp).

#include "semap/sim/houses.hpp"

#include <string>

#include "semap/core/error.hpp"
#include "semap/core/seeder.hpp"

namespace semap::sim {

namespace {

int addRoom(world::WorldModel& w, const std::string& name) {
  w.rooms.push_back({name, {}});
  return static_cast<int>(w.rooms.size()) - 1;
}

int addPlacement(world::WorldModel& w, const std::string& name, int room, double x, double y) {
  world::Placement p;
  p.name = name;
  p.room = room;
  p.position = {x, y};
  w.placements.push_back(p);
  return static_cast<int>(w.placements.size()) - 1;
}

void addDoor(world::WorldModel& w, int a, int b, double x, double y) {
  world::Connection c;
  c.from = a;
  c.to = b;
  c.distance = 0;
  c.fromSide = {x, y};
  c.toSide = {x, y};
  c.pointGiven = true;
  c.kind = "door";
  w.connections.push_back(c);
}

void addObject(world::WorldModel& w, const std::string& name, const std::string& kind, double litres) {
  world::Object o;
  o.name = name;
  o.kind = kind;
  o.volumeLitres = litres;
  for (size_t q = 0; q < w.placements.size(); ++q) o.placements.push_back(static_cast<int>(q));
  w.objects.push_back(o);
}

void roomPartitions(world::WorldModel& w) {
  w.partitions.clear();
  for (size_t r = 0; r < w.rooms.size(); ++r) {
    world::Partition p;
    p.name = w.rooms[r].name;
    p.placements = w.placementsIn(static_cast<int>(r));
    if (!p.placements.empty()) w.partitions.push_back(p);
  }
  w.partitioner = "rooms";
}

/// The parameter values of examples/apartment/equipment.world, where the
/// paper gives none (docs/dsl-reference.md, "Values chosen for the apartment"):
/// the houses built here carry the same robot and sensor as the world files.
void defaults(world::WorldModel& w) {
  w.robot.moveCostPerMetre = 0.05;
  w.robot.perceiveCost = 0.05;
  w.sensor.maxDetection = 0.95;
  w.sensor.distanceDecay = 0.8;
  w.sensor.referenceVolume = 0.1;
  w.sensor.falsePositive = 0.05;
  w.sensor.range = 3.0;
  w.belief.decayRate = 0.01;
  w.objective.beta = 0.9;
  w.objective.commitReward = 0.19;
  w.discount = 0.95;
}

}  // namespace

world::WorldModel paperApartment(ApartmentLayout layout) {
  world::WorldModel w;
  w.name = layout == ApartmentLayout::SemanticMapping ? "apartment" : "apartment_carry";
  // 10 m x 8 m: kitchen (0-4, 0-4), living room (4-10, 0-4), dining room
  // (4-10, 4-8), bedroom (0-4, 4-8); doors kitchen-living, living-dining,
  // living-bedroom (through a corridor point at (4, 4)).
  const int kitchen = addRoom(w, "kitchen");
  const int living = addRoom(w, "living_room");
  const int dining = addRoom(w, "dining_room");
  const int bedroom = addRoom(w, "bedroom");
  addPlacement(w, "kitchen_table", kitchen, 1.5, 2.0);
  addPlacement(w, "kitchen_cabinet", kitchen, 0.5, 0.5);
  addPlacement(w, "coffee_table", living, 7.0, 2.0);
  addPlacement(w, "sideboard", living, 9.5, 0.5);
  if (layout == ApartmentLayout::SemanticMapping) addPlacement(w, "bookshelf", living, 9.5, 3.5);
  addPlacement(w, "dining_table", dining, 7.0, 6.0);
  if (layout == ApartmentLayout::SemanticMapping) {
    addPlacement(w, "bed", bedroom, 1.5, 6.0);
    addPlacement(w, "night_stand", bedroom, 0.5, 7.5);
  }
  addDoor(w, kitchen, living, 4.0, 2.0);
  addDoor(w, living, dining, 7.0, 4.0);
  if (layout == ApartmentLayout::SemanticMapping) addDoor(w, living, bedroom, 4.0, 4.0);
  else w.rooms.pop_back();  // Table 3 has no bedroom placement
  addObject(w, "mug_gray", "mug", 0.35);
  addObject(w, "cocacola", "can", 0.33);
  addObject(w, "pringles", "box", 1.2);
  if (layout == ApartmentLayout::CarryTask) w.objects.erase(w.objects.begin());  // cocacola, pringles
  w.robot.startPlacement = 0;
  defaults(w);
  if (layout == ApartmentLayout::CarryTask) {
    w.robot.hasGripper = true;
    w.objective.kind = world::Objective::Kind::Task;
    w.objective.carried = w.findObject("cocacola");
    w.objective.target = w.findObject("pringles");
    w.objective.taskReward = 10;
  }
  roomPartitions(w);
  return w;
}

world::WorldModel generatedHouse(int rooms, int objects, uint64_t seed) {
  if (rooms < 1) throw Error("generatedHouse: needs at least one room");
  if (objects < 1) throw Error("generatedHouse: needs at least one object");
  world::WorldModel w;
  w.name = "house" + std::to_string(rooms);
  Rng rng = Seeder(seed).stream("houses.generated", static_cast<uint64_t>(rooms));
  std::uniform_int_distribution<int> count(1, 3);
  const double size = 4.0;
  for (int r = 0; r < rooms; ++r) {
    const int room = addRoom(w, "room" + std::to_string(r));
    const double x0 = (r % 4) * size;
    const double y0 = (r / 4) * size;
    const int n = count(rng);
    for (int k = 0; k < n; ++k)
      addPlacement(w, "room" + std::to_string(r) + "_p" + std::to_string(k), room, x0 + 1.0 + 1.0 * k,
                   y0 + 1.0 + 0.8 * (k % 2));
    if (r % 4 != 0) addDoor(w, room - 1, room, x0, y0 + size / 2);
    if (r >= 4) addDoor(w, room - 4, room, x0 + size / 2, y0);
  }
  for (int i = 0; i < objects; ++i) addObject(w, "object" + std::to_string(i), "thing", 0.5);
  w.robot.startPlacement = 0;
  defaults(w);
  roomPartitions(w);
  return w;
}

}  // namespace semap::sim
