#pragma once
/// @file When an anytime solver stops, and how it says why (OMPL's
/// PlannerTerminationCondition and PlannerStatus in spirit).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>
#include <string>

namespace semap::pomdp {

/// Time, precision, iteration and cancel limits; whichever comes first.
struct Termination {
  double timeLimitSeconds = std::numeric_limits<double>::infinity();
  /// Stop when upper - lower at the initial belief is at most this (solvers with
  /// an upper bound), or when an iteration changes no value by more (others).
  double precision = 1e-3;
  int64_t maxIterations = std::numeric_limits<int64_t>::max();
  /// Set from another thread to stop a solve early; may be null.
  const std::atomic<bool>* cancel = nullptr;
};

/// Why a solve stopped.
enum class SolveStatus {
  Converged,       ///< reached the precision target
  TimeLimit,       ///< ran out of time; the result is the best so far
  IterationLimit,  ///< ran out of iterations
  Cancelled,       ///< the cancel flag was set
  Failed           ///< could not solve (the message says why)
};
std::string toString(SolveStatus status);

/// Wall-clock helper for solvers: started at construction.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace semap::pomdp
