#pragma once
// Helpers shared by the compiler's source files (not part of the SDK).
#include <ostream>
#include <string>
#include <vector>

#include "semap/compile/compiler.hpp"
#include "semap/logic/ground_program.hpp"

namespace semap::compile {

/// A ProbLog atom for a user name: as is when it is a plain lower-case
/// identifier, quoted otherwise.
std::string atom(const std::string& name);
/// A float literal ProbLog reads as a float.
std::string number(double value);
std::string atAtom(const world::WorldModel& w, int object, int placement);
std::string detectedAtom(const world::WorldModel& w, int object, int robotPlacement, int event);
/// Rooms, placements, distances, objects, the sensor law and the user's clauses.
void writeKnowledgeBase(std::ostream& out, const world::WorldModel& w, bool withKnowledge = true);
/// One annotated disjunction per object carrying `belief`.
void writeBelief(std::ostream& out, const world::WorldModel& w, const GlobalBelief& belief);
/// perception/2 facts and evidence on detected/3, one event per observation.
/// query(at(O,Q)) for every object and each of its placements.
void writeLocationQueries(std::ostream& out, const world::WorldModel& w);
void writeObservations(std::ostream& out, const world::WorldModel& w, const std::vector<Observation>& observations);

}  // namespace semap::compile

namespace semap::compile {
/// Reads generated ProbLog `text` (written with withKnowledge = false) and
/// the world's inline knowledge clauses (read at their own file:line:col, so
/// errors in them point into the world file) with the logic engine, and
/// grounds it for its queries and evidence. Throws InputError with the
/// rendered diagnostics on a bad program.
logic::GroundProgram groundProgramText(const std::string& text, const std::string& name, const world::WorldModel& w);
}  // namespace semap::compile
