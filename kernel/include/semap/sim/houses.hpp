#pragma once
/// @file World models built in code, for unit tests and the partitioning
/// benchmark: a small apartment with the rooms, placements and objects of the
/// paper's Tables 1 and 3, and generated houses of any number of rooms. They
/// share the robot and sensor values of examples/apartment/equipment.world;
/// the experiments themselves read the .world files of examples/apartment.

#include <cstdint>

#include "semap/world/world_model.hpp"

namespace semap::sim {

/// Which placements the apartment has: Table 1 (8: the semantic-mapping
/// experiments) or Table 3 (5: the carry task).
enum class ApartmentLayout { SemanticMapping, CarryTask };

/// An apartment with the paper's rooms (kitchen, living room, dining room,
/// bedroom), placements and objects mug_gray, cocacola, pringles (every
/// placement possible), rooms as explicit partitions, the robot starting at
/// the kitchen table, and equipment.world's robot and sensor. A test fixture:
/// its coordinates, doors and volumes are simpler than examples/apartment's
/// (which the experiments use). No scenario.
world::WorldModel paperApartment(ApartmentLayout layout = ApartmentLayout::SemanticMapping);

/// A house of `rooms` rooms in a row of a grid (4 per row), each with 1 to 3
/// placements (drawn from `seed`), connected by doors to its neighbours, with
/// `objects` objects and one partition per room.
world::WorldModel generatedHouse(int rooms, int objects = 2, uint64_t seed = 1);

}  // namespace semap::sim
