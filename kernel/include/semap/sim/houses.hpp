#pragma once
/// @file World models built in code: the paper's apartment (Table 1, Table 3)
/// and generated houses of any number of rooms, for tests and the
/// partitioning benchmark (the .world files of examples/ describe the same
/// apartment in the DSL).

#include <cstdint>

#include "semap/world/world_model.hpp"

namespace semap::sim {

/// Which placements the apartment has: Table 1 (8: the semantic-mapping
/// experiments) or Table 3 (5: the carry task).
enum class ApartmentLayout { SemanticMapping, CarryTask };

/// The paper's apartment: kitchen, living room, dining room and bedroom,
/// objects mug_gray, cocacola, pringles (every placement possible), the
/// robot starting at the kitchen table, rooms as explicit partitions, and the
/// parameter values docs/experiments.md states. No scenario.
world::WorldModel paperApartment(ApartmentLayout layout = ApartmentLayout::SemanticMapping);

/// A house of `rooms` rooms in a row of a grid (4 per row), each with 1 to 3
/// placements (drawn from `seed`), connected by doors to its neighbours, with
/// `objects` objects and one partition per room.
world::WorldModel generatedHouse(int rooms, int objects = 2, uint64_t seed = 1);

}  // namespace semap::sim
