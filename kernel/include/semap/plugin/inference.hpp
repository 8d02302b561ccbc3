#pragma once
/// @file The InferenceBackend category: marginals of a ground probabilistic
/// logic program.

#include <cmath>
#include <limits>
#include <string>
#include <utility>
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
  double evidenceProbability = 1.0;  ///< P(e) (estimated for sampling); 0 where P(e) is below the double range
  size_t samples = 0;                ///< sampling: samples drawn (accepted weight for rejection)
  /// ln P(e), finite however small P(e) is (a thousand observations of 1/2
  /// are 2^-1000, past what a double holds). A backend that leaves it NaN
  /// gets ln(evidenceProbability) from the kernel's guard, which refuses one
  /// that disagrees with evidenceProbability where that is a normal double.
  double logEvidenceProbability = std::numeric_limits<double>::quiet_NaN();

  /// ln P(e): logEvidenceProbability, or ln(evidenceProbability) where a
  /// backend outside the guard left it unset.
  double logEvidence() const {
    return std::isnan(logEvidenceProbability) ? std::log(evidenceProbability) : logEvidenceProbability;
  }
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

/// A most probable explanation: the most probable possible world (a truth
/// value for every probabilistic fact of the prepared program) in which the
/// evidence holds, as ProbLog2's `mpe` task finds it.
struct Explanation {
  std::vector<char> facts;    ///< per fact of the prepared program: 1 true, 0 false
  double logProbability = 0;  ///< ln P(world): the joint probability, not conditioned on the evidence
};

/// An optional interface an inference backend may implement besides
/// InferenceBackend: the kernel finds it with dynamic_cast (`semap prob
/// --mpe`), so backends without it, and plugins built before it existed,
/// are unaffected (docs/abi-policy.md, "Optional interfaces").
class SEMAP_VISIBLE ExplanationBackend {
 public:
  /// Defined in libsemap (the key function).
  virtual ~ExplanationBackend();
  /// The most probable world of the prepared program under `evidence` (the
  /// program's own when `evidence` is empty and `useProgramEvidence` is
  /// true); ties are broken arbitrarily but deterministically. Throws
  /// ModelError when P(evidence) = 0.
  virtual Explanation mostProbableExplanation(const std::vector<logic::EvidenceItem>& evidence,
                                              bool useProgramEvidence = true) = 0;
};

/// An optional interface an inference backend may implement besides
/// InferenceBackend, found with dynamic_cast like ExplanationBackend: what its
/// last prepare() and marginals() did (the exact backend: the compiler its
/// race kept, circuit sizes, search counts), as (name, value) pairs in a
/// fixed order, for `semap prob --stats` and for logs.
class SEMAP_VISIBLE InferenceStatistics {
 public:
  /// Defined in libsemap (the key function).
  virtual ~InferenceStatistics();
  virtual std::vector<std::pair<std::string, std::string>> statistics() const = 0;
};

}  // namespace semap
