#include "semap/plugin/plugin.hpp"

#include <iomanip>
#include <sstream>

#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/plugin/inference.hpp"
#include "semap/plugin/partitioner.hpp"
#include "semap/plugin/solver.hpp"
#include "semap/pomdp/backup.hpp"

namespace semap {

// Key functions: the vtables and type_info of the plugin interfaces are
// emitted here, in libsemap, so a plugin's dynamic_cast and the kernel's
// agree on one type_info object per interface.
Plugin::~Plugin() = default;
Solver::~Solver() = default;
InferenceBackend::~InferenceBackend() = default;
ExplanationBackend::~ExplanationBackend() = default;
InferenceStatistics::~InferenceStatistics() = default;
Partitioner::~Partitioner() = default;

SolveResult stoppedDuringSetUp(const pomdp::Model& model, const pomdp::Vector& initialBelief, pomdp::SolveStatus status,
                               double seconds, const std::string& during) {
  SolveResult result;
  result.status = status;
  result.policy.numStates = model.numStates();
  result.policy.vectors.push_back(pomdp::minRewardVector(model));
  result.lowerBound = result.policy.value(initialBelief);
  result.seconds = seconds;
  std::ostringstream note;
  note << "stopped while " << during << ", after " << std::setprecision(3) << seconds
       << " s: the policy is the one vector min R / (1 - gamma)";
  result.message = note.str();
  return result;
}

std::string toString(Category category) {
  switch (category) {
    case Category::Solver: return "solver";
    case Category::Inference: return "inference";
    case Category::Partitioner: return "partitioner";
  }
  return "unknown";
}

Category parseCategory(const std::string& text) {
  if (text == "solver") return Category::Solver;
  if (text == "inference") return Category::Inference;
  if (text == "partitioner") return Category::Partitioner;
  static const std::vector<std::string> names{"solver", "inference", "partitioner"};
  std::string hint = didYouMean(text, names);
  throw InputError("unknown plugin category '" + text + "' (one of solver, inference, partitioner)" +
                   (hint.empty() ? "" : "; " + hint));
}

}  // namespace semap
