#pragma once
/// @file The exact inference backend: ground program -> OBDD (bottom-up
/// apply, static variable order) or d-DNNF (Tseitin CNF, top-down search
/// with component caching: ddnnf.hpp) -> weighted model counting. The
/// circuit is kept, so new fact probabilities only re-evaluate it.

#include <map>
#include <memory>
#include <vector>

#include "bdd.hpp"
#include "ddnnf.hpp"
#include "semap/core/error.hpp"
#include "semap/plugin/inference.hpp"
#include "variable_order.hpp"

namespace semap::inference {

/// Exact marginals by knowledge compilation into an OBDD or a d-DNNF
/// (parameter `compiler`), and most probable explanations by max-product
/// over the same circuit.
class ExactBackend : public InferenceBackend, public ExplanationBackend, public InferenceStatistics {
 public:
  /// What the last prepare() and marginals() built, for benchmarks and logs.
  struct Stats {
    size_t variables = 0;      ///< BDD variables (one per fact; a group's facts chained), or CNF variables
    size_t compiledNodes = 0;  ///< ground nodes compiled
    size_t bddNodes = 0;       ///< nodes the manager holds (d-DNNF: nodes of the circuits kept)
    size_t circuitNodes = 0;   ///< nodes the last evaluation swept
    size_t circuitEdges = 0;   ///< d-DNNF: edges of the last circuit compiled
    DdnnfStats search;         ///< d-DNNF: the last compilation's search
    const char* compiler = "obdd";  ///< the circuit prepare() kept: "obdd" or "ddnnf"
    double orderSeconds = 0;
    double compileSeconds = 0;  ///< last prepare's compilation of queries and program evidence
  };

  ExactBackend();
  PluginInfo info() const override;
  Capabilities capabilities() const override;
  std::vector<ParamSpec> parameters() const override;
  void configure(const ParamSet& params) override;
  void prepare(const logic::GroundProgram& program) override;
  InferenceResult marginals(const std::vector<logic::EvidenceItem>& evidence, bool useProgramEvidence = true) override;
  void setProbabilities(const std::vector<logic::ProbabilityUpdate>& updates) override;
  /// MPE on the compiled evidence (mpe.cpp).
  Explanation mostProbableExplanation(const std::vector<logic::EvidenceItem>& evidence,
                                      bool useProgramEvidence = true) override;
  const Stats& stats() const { return stats_; }
  /// stats() as text: the compiler kept, its circuit, compile time (and the
  /// d-DNNF's search counts).
  std::vector<std::pair<std::string, std::string>> statistics() const override;

 private:
  struct EvidenceEntry {
    Bdd::Ref evidence = Bdd::kTrue;
    std::vector<Bdd::Ref> conditioned;  ///< query AND evidence, per query
    std::vector<uint32_t> sweep;
  };

  void build(const std::vector<int>& order, const std::vector<logic::Literal>& roots, size_t maxNodes);
  void compileNodes(const std::vector<int>& roots);
  Bdd::Ref literalBdd(logic::Literal l) const;
  void updateWeights(int fact);
  void updateGroupWeights(int group);
  EvidenceEntry& entryFor(const std::vector<logic::Literal>& key);
  /// The evidence a call uses, checked against the program, as a sorted key.
  std::vector<logic::Literal> usedEvidence(const std::vector<logic::EvidenceItem>& evidence,
                                           bool useProgramEvidence) const;
  /// The ModelError for evidence of probability 0, naming its literals.
  ImpossibleEvidence impossibleEvidence(const std::vector<logic::Literal>& key) const;
  std::string literalName(logic::Literal l) const;

  // the d-DNNF route (ddnnf_backend.cpp): CNF variable i is ground node i,
  // then each group's "none" and ladder variables
  /// Compiles the program's own evidence set; throws ModelError past the
  /// limits, leaving the backend unprepared.
  void prepareDdnnf(size_t maxNodes, size_t maxWork);
  void setDdnnfWeights();
  uint32_t cnfLiteral(logic::Literal l) const;
  const Ddnnf& circuitFor(const std::vector<logic::Literal>& key, size_t maxNodes, size_t maxWork);
  InferenceResult marginalsDdnnf(const std::vector<logic::Literal>& key);
  Explanation explainDdnnf(const std::vector<logic::Literal>& key);

  logic::GroundProgram program_;
  bool prepared_ = false;
  std::unique_ptr<Bdd> bdd_;
  std::vector<uint32_t> factLevel_;     ///< fact -> its (chain) variable's level
  std::vector<Bdd::Ref> factBdd_;       ///< fact -> its function over the variables
  std::vector<Bdd::Ref> nodeBdd_;       ///< ground node -> its BDD (kUncompiled until needed)
  std::vector<double> pTrue_, pFalse_;  ///< per level
  std::map<std::vector<logic::Literal>, EvidenceEntry> cache_;
  EvidenceEntry uncached_;  ///< the last set computed past the cache's budget
  size_t baseSize_ = 0;     ///< nodes of the program's own circuits (after build)
  size_t liveSize_ = 0;     ///< nodes after the last compaction
  std::vector<Scaled> pos_, neg_;
  Stats stats_;

  bool ddnnf_ = false;
  Cnf groupCnf_;                   ///< the true node's unit and the groups' exactly-one constraints
  std::vector<uint32_t> noneVar_;  ///< per group: the variable of "no member"
  std::vector<char> named_;        ///< per CNF variable: whether the circuits keep its literals
  std::vector<double> weight_;     ///< per CNF literal
  std::map<std::vector<logic::Literal>, Ddnnf> circuits_;
  size_t circuitNodes_ = 0;  ///< nodes of the circuits kept
  Ddnnf uncachedCircuit_;
  std::vector<Scaled> dValue_, dDerivative_;
};

}  // namespace semap::inference
