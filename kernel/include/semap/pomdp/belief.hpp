#pragma once
/// @file Beliefs over a flat Model: the Bayes update of Eq. 1 of the paper,
/// observation probabilities, and sampling helpers for simulation.

#include "semap/core/seeder.hpp"
#include "semap/pomdp/model.hpp"

namespace semap::pomdp {

/// The predicted next-state distribution sum_s T(s,a,s') b(s).
Vector predictBelief(const Model& model, const Vector& belief, int action);

/// p(o | b, a) for every observation o (sums to 1).
Vector observationDistribution(const Model& model, const Vector& belief, int action);

/// p(o | b, a) = sum_{s'} O(s',a,o) sum_s T(s,a,s') b(s).
double observationProbability(const Model& model, const Vector& belief, int action, int observation);

/// Eq. 1: b'(s') proportional to O(s',a,o) sum_s T(s,a,s') b(s). Throws
/// ModelError naming the action and observation when p(o|b,a) = 0. When
/// `probability` is given it receives p(o|b,a).
Vector updateBelief(const Model& model, const Vector& belief, int action, int observation,
                    double* probability = nullptr);

/// A uniform double in [0, 1) from 53 random bits (the same on every platform).
double uniform01(Rng& rng);
/// An index drawn from the (unnormalised, non-negative) weights.
int sampleIndex(const Vector& weights, Rng& rng);
/// A state drawn from the belief.
int sampleState(const Vector& belief, Rng& rng);
/// s' drawn from T(s, a, .).
int sampleNextState(const Model& model, int state, int action, Rng& rng);
/// o drawn from O(s', a, .).
int sampleObservation(const Model& model, int nextState, int action, Rng& rng);

}  // namespace semap::pomdp
