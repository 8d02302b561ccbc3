// The true house of a simulated run (see simulator.hpp).

#include "semap/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "semap/core/error.hpp"
#include "semap/pomdp/belief.hpp"

namespace semap::sim {

Simulator::Simulator(const world::WorldModel& world, const world::Scenario& scenario, const Seeder& seeder)
    : world_(world), scenario_(scenario), camera_(seeder.stream("simulator.camera")) {
  const int numObjects = static_cast<int>(world.objects.size());
  const int numPlacements = static_cast<int>(world.placements.size());
  if (static_cast<int>(scenario.initialPlacement.size()) != numObjects)
    throw InputError("scenario '" + scenario.name + "' places " + std::to_string(scenario.initialPlacement.size()) +
                     " objects, the world has " + std::to_string(numObjects));
  for (int i = 0; i < numObjects; ++i)
    if (scenario.initialPlacement[i] < 0 || scenario.initialPlacement[i] >= numPlacements)
      throw InputError("scenario '" + scenario.name + "' gives object '" + world.objects[i].name +
                       "' no valid initial placement");
  for (const auto& m : scenario.moves)
    if (m.object < 0 || m.object >= numObjects || m.placement < 0 || m.placement >= numPlacements)
      throw InputError("scenario '" + scenario.name + "': a move at step " + std::to_string(m.step) +
                       " names no valid object or placement");
  if (world.robot.startPlacement < 0 || world.robot.startPlacement >= numPlacements)
    throw InputError("the robot's start placement is not a placement of the world");
  state_.robotPlacement = world.robot.startPlacement;
  state_.overrides.assign(numObjects, -1);
  state_.overrideStep.assign(numObjects, -1);
}

void Simulator::moveRobot(int placement) {
  if (placement < 0 || placement >= static_cast<int>(world_.placements.size()))
    throw Error("simulator: no placement " + std::to_string(placement));
  if (!std::isfinite(world_.travelDistance(state_.robotPlacement, placement)))
    throw Error("simulator: the robot cannot reach '" + world_.placements[placement].name + "' from '" +
                world_.placements[state_.robotPlacement].name + "'");
  state_.robotPlacement = placement;
}

int Simulator::truePlacement(int object) const {
  if (object < 0 || object >= static_cast<int>(world_.objects.size()))
    throw Error("simulator: no object " + std::to_string(object));
  if (state_.held == object) return state_.robotPlacement;
  // A scenario move after the robot's placement wins: a person moved it again.
  int scheduled = scenario_.placementAt(object, state_.step);
  if (state_.overrides[object] < 0) return scheduled;
  int lastMoveStep = -1;
  for (const auto& m : scenario_.moves)
    if (m.object == object && m.step <= state_.step) lastMoveStep = m.step;
  return lastMoveStep > state_.overrideStep[object] ? scheduled : state_.overrides[object];
}

std::vector<int> Simulator::truePlacements() const {
  std::vector<int> out(world_.objects.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = truePlacement(static_cast<int>(i));
  return out;
}

double Simulator::trueDetectionProbability(int object) const {
  const int where = truePlacement(object);
  const double d = world_.travelDistance(state_.robotPlacement, where);
  return world_.sensor.probabilityYes(d, world_.objects[object].volumeLitres, scenario_.sensorErrorFactor);
}

bool Simulator::camera(int object) {
  const double p = trueDetectionProbability(object);
  return pomdp::uniform01(camera_) < p;
}

std::vector<bool> Simulator::look(const std::vector<int>& objects) {
  std::vector<bool> seen;
  seen.reserve(objects.size());
  for (int object : objects) seen.push_back(camera(object));
  return seen;
}

bool Simulator::grasp(int object) {
  if (state_.held >= 0) return false;
  if (truePlacement(object) != state_.robotPlacement) return false;
  state_.held = object;
  return true;
}

bool Simulator::place(int beside) {
  if (state_.held < 0) return false;
  if (beside >= 0 && truePlacement(beside) != state_.robotPlacement) return false;  // the robot keeps it
  // nor where the object cannot be (its 'only at'/'only in': it does not fit there)
  const auto& domain = world_.objects[static_cast<size_t>(state_.held)].placements;
  if (std::find(domain.begin(), domain.end(), state_.robotPlacement) == domain.end()) return false;
  state_.overrides[state_.held] = state_.robotPlacement;
  state_.overrideStep[state_.held] = state_.step;
  state_.held = -1;
  return true;
}

bool Simulator::taskComplete(int carried, int target) const {
  if (carried < 0 || target < 0 || state_.held == carried) return false;
  return truePlacement(carried) == truePlacement(target);
}

SimulatorState Simulator::state() const {
  SimulatorState s = state_;
  std::ostringstream out;
  out << camera_;
  s.rngState = out.str();
  return s;
}

void Simulator::restore(const SimulatorState& state) {
  if (state.overrides.size() != world_.objects.size() || state.overrideStep.size() != world_.objects.size())
    throw InputError("simulator state is for " + std::to_string(state.overrides.size()) + " objects, the world has " +
                     std::to_string(world_.objects.size()));
  const int placements = static_cast<int>(world_.placements.size());
  const int objects = static_cast<int>(world_.objects.size());
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw InputError("simulator state: " + what);
  };
  require(state.step >= 0, "the step " + std::to_string(state.step) + " is negative");
  require(state.robotPlacement >= 0 && state.robotPlacement < placements,
          "the robot stands at placement " + std::to_string(state.robotPlacement) + " of " + std::to_string(placements));
  require(state.held >= -1 && state.held < objects,
          "the gripper holds object " + std::to_string(state.held) + " of " + std::to_string(objects));
  for (int i = 0; i < objects; ++i) {
    const int q = state.overrides[static_cast<size_t>(i)];
    const int at = state.overrideStep[static_cast<size_t>(i)];
    require(q >= -1 && q < placements, "object " + world_.objects[static_cast<size_t>(i)].name + " was put at placement " +
                                           std::to_string(q) + " of " + std::to_string(placements));
    require(at >= -1 && at <= state.step, "object " + world_.objects[static_cast<size_t>(i)].name +
                                              " was put down at step " + std::to_string(at) + ", after step " +
                                              std::to_string(state.step));
  }
  std::istringstream in(state.rngState);
  Rng rng;
  in >> rng;
  if (in.fail()) throw InputError("simulator state: the camera's random stream cannot be read");
  state_ = state;
  state_.rngState.clear();
  camera_ = rng;
}

}  // namespace semap::sim
