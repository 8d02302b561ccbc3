#pragma once
// Models the SARSOP tests and the bench driver build in code.

#include <cstdint>
#include <string>

#include "semap/pomdp/model.hpp"

namespace semap::sarsop::testmodels {

/// Kaelbling's tiger (tiger.95): listen -1 (0.85 accurate), open +10 / -100, gamma 0.95.
pomdp::Model tiger();
/// A random sparse POMDP (each row of T and O has at most `fanout` successors), seeded.
pomdp::Model randomModel(uint64_t seed, int states, int actions, int observations, int fanout);
/// A room with two objects, each at one of `places` places, found by looking
/// at one place at a time (a noisy yes/no per object, right with `accuracy`);
/// one information-reward factor per object (R_c = commitReward, R_i = 9 R_c,
/// so beta = 0.9).
/// With `wait`, a last action "wait" is free, changes nothing and observes
/// "none" for certain (the compiled partitions' doNothing).
pomdp::Model irRoom(int places = 3, double accuracy = 0.9, bool wait = false, double commitReward = 1.0);
/// A compiled room of one placement: the object is there or elsewhere
/// ("none", 2/3); a look (cost 0.1) answers yes with 0.9 where it is, 0.05
/// where it is not; a move to the same spot (cost 0.1) and a free wait
/// change nothing; one IR factor commits to "here" or "none".
pomdp::Model oneSpotRoom(double commitReward);
/// Path of a problem in the shared benchmark folder.
std::string sharedProblem(const std::string& file);

}  // namespace semap::sarsop::testmodels
