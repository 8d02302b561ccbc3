#pragma once
/// @file One root seed split into independent, named random streams, so a
/// run is reproducible from the single seed it prints.

#include <cstdint>
#include <random>
#include <string>

namespace semap {

/// The random engine used everywhere in semap.
using Rng = std::mt19937_64;

/// Splits a root seed into named streams: `stream("simulator")` is the same
/// generator state in every run with the same root seed, whatever else was
/// drawn before, and unrelated to `stream("solver")`.
class Seeder {
 public:
  explicit Seeder(uint64_t root = 0) : root_(root) {}
  uint64_t root() const noexcept { return root_; }
  /// Seed of the named stream (SplitMix64 of the root mixed with a hash of the name).
  uint64_t seedFor(const std::string& name, uint64_t index = 0) const;
  /// A generator for the named stream; `index` gives sub-streams (e.g. per run).
  Rng stream(const std::string& name, uint64_t index = 0) const { return Rng(seedFor(name, index)); }
  /// A child seeder for a named component, itself splittable.
  Seeder child(const std::string& name) const { return Seeder(seedFor(name)); }

 private:
  uint64_t root_;
};

/// SplitMix64 step: a well-mixed 64-bit function used to derive seeds.
uint64_t splitmix64(uint64_t x);

}  // namespace semap
