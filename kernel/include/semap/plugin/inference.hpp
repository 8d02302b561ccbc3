#pragma once
/// @file The InferenceBackend category: marginals of a ground probabilistic
/// logic program.

#include <string>
#include <vector>

#include "semap/logic/ground_program.hpp"
#include "semap/plugin/plugin.hpp"

namespace semap {

/// One answer: P(query | evidence), with a standard error for sampling (0 if exact).
struct Marginal {
  std::string query;
  double probability = 0;
  double standardError = 0;
};

/// Result of one inference call.
struct InferenceResult {
  std::vector<Marginal> marginals;   ///< in the order of the program's queries
  double evidenceProbability = 1.0;  ///< P(e) (estimated for sampling)
  size_t samples = 0;                ///< sampling: samples drawn (accepted weight for rejection)
};

/// The inference plugin category (see docs/plugin-guide.md).
class SEMAP_VISIBLE InferenceBackend : public Plugin {
 public:
  /// Defined in libsemap (the key function).
  ~InferenceBackend() override;
  /// Takes a ground program (compiles it, for exact backends). The program's
  /// queries are what later calls answer.
  virtual void prepare(const logic::GroundProgram& program) = 0;
  /// Marginals of every query under `evidence` (literals of the prepared
  /// program); the program's own evidence is used when `evidence` is empty and
  /// `useProgramEvidence` is true. Throws ModelError when P(evidence) = 0.
  virtual InferenceResult marginals(const std::vector<logic::EvidenceItem>& evidence,
                                    bool useProgramEvidence = true) = 0;
  /// Changes the probability of probabilistic facts (by fact index) without
  /// re-preparing: the next marginals() uses them.
  virtual void setProbabilities(const std::vector<logic::ProbabilityUpdate>& updates) = 0;
  /// Seeds sampling backends (ignored by exact ones).
  virtual void setSeed(uint64_t seed) { (void)seed; }
};

}  // namespace semap
