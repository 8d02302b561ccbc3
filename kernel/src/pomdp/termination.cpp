#include "semap/pomdp/termination.hpp"

namespace semap::pomdp {

std::string toString(SolveStatus status) {
  switch (status) {
    case SolveStatus::Converged: return "converged";
    case SolveStatus::TimeLimit: return "time_limit";
    case SolveStatus::IterationLimit: return "iteration_limit";
    case SolveStatus::Cancelled: return "cancelled";
    case SolveStatus::Failed: return "failed";
  }
  return "failed";
}

}  // namespace semap::pomdp
