// The Compiler: holds the world and the inference backend, and answers the
// questions POMDP generation and the global belief update ask of the
// knowledge base. Every probability here comes from inference on the ProbLog
// program that problogProgram() writes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "compile_internal.hpp"
#include "semap/core/error.hpp"
#include "semap/core/log.hpp"

namespace semap::compile {

namespace {
constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

/// Index of the query named `name` in a ground program, -1 if absent.
int findQuery(const logic::GroundProgram& g, const std::string& name) {
  for (size_t i = 0; i < g.queries.size(); ++i)
    if (g.queries[i].name == name) return static_cast<int>(i);
  return -1;
}

/// The literal of the probabilistic fact (AD head) named `name`, 0 if absent.
logic::Literal findFact(const logic::GroundProgram& g, const std::string& name) {
  for (size_t i = 0; i < g.facts.size(); ++i)
    if (g.facts[i].name == name) return g.factLiteral(static_cast<int>(i));
  return 0;
}
}  // namespace

Compiler::Compiler(const world::WorldModel& world, std::shared_ptr<InferenceBackend> backend)
    : world_(world), backend_(std::move(backend)) {
  if (!backend_) throw Error("Compiler: no inference backend");
  const size_t n = world_.placements.size();
  detectionCache_.assign(world_.objects.size() * n * n, kUnset);
}

void Compiler::computeDetectionTable(int object) {
  // One program for the object: its location as an annotated disjunction, a
  // perception event from every placement, and a query per event. Each
  // placement q is then evidence at(object, q) on the same prepared program,
  // so the backend compiles once per object.
  const auto& w = world_;
  const size_t n = w.placements.size();
  std::ostringstream text;
  text << "% detection probabilities of object '" << w.objects[object].name << "'\n";
  writeKnowledgeBase(text, w, false);
  // Each table row is conditioned on the object's location, so its own prior
  // does not enter; uniform keeps every location possible (a prior of 0 at a
  // placement, "I know where it is", would make that row's evidence impossible).
  GlobalBelief belief = GlobalBelief::initial(w);
  auto& own = belief.perObject[static_cast<size_t>(object)];
  std::fill(own.begin(), own.end(), 1.0 / static_cast<double>(own.size()));
  writeBelief(text, w, belief);
  for (size_t r = 0; r < n; ++r) {
    text << "perception(" << r + 1 << "," << atom(w.placements[r].name) << ").\n";
    text << "query(" << detectedAtom(w, object, static_cast<int>(r), static_cast<int>(r + 1)) << ").\n";
  }
  logic::GroundProgram g = groundProgramText(text.str(), "<detection:" + w.objects[object].name + ">", w);
  std::vector<int> queryOf(n);
  for (size_t r = 0; r < n; ++r) {
    queryOf[r] = findQuery(g, detectedAtom(w, object, static_cast<int>(r), static_cast<int>(r + 1)));
    if (queryOf[r] < 0) throw ModelError("compiler: the program did not ground the detection query of event " +
                                         std::to_string(r + 1));
  }
  backend_->prepare(g);
  for (int q : w.objects[object].placements) {
    logic::Literal at = findFact(g, atAtom(w, object, q));
    if (at == 0) throw ModelError("compiler: the program has no fact " + atAtom(w, object, q));
    InferenceResult result = backend_->marginals({{at, true}}, false);
    for (size_t r = 0; r < n; ++r)
      detectionCache_[(static_cast<size_t>(object) * n + q) * n + r] = result.marginals.at(queryOf[r]).probability;
  }
}

double Compiler::detectionProbability(int object, int placement, int robotPlacement) {
  const size_t n = world_.placements.size();
  const size_t index = (static_cast<size_t>(object) * n + placement) * n + robotPlacement;
  if (std::isnan(detectionCache_.at(index))) computeDetectionTable(object);
  double p = detectionCache_[index];
  if (std::isnan(p))
    throw ModelError("compiler: placement '" + world_.placements[placement].name + "' is not a possible location of '" +
                     world_.objects[object].name + "'");
  return p;
}

double Compiler::falsePositiveProbability(int object, int robotPlacement) {
  (void)object;
  (void)robotPlacement;
  // Only used for `none` in a partition holding every placement of the
  // object, a value of probability 0 (no world puts the object outside):
  // the program has no event for it, so the sensor's own false-positive
  // rate stands in.
  return world_.sensor.probabilityYesAbsent();
}

const GlobalBelief& Compiler::initialBelief() {
  if (initial_) return *initial_;
  const auto& w = world_;
  GlobalBelief prior = GlobalBelief::initial(w);
  const bool declaresEvidence = std::any_of(w.knowledge.begin(), w.knowledge.end(), [](const auto& k) {
    return k.text.find("evidence") != std::string::npos;  // any mention: grounding decides
  });
  if (!declaresEvidence) return initial_.emplace(std::move(prior));
  std::ostringstream text;
  writeKnowledgeBase(text, w, false);
  writeBelief(text, w, prior);
  writeLocationQueries(text, w);
  logic::GroundProgram g = groundProgramText(text.str(), "<initial belief>", w);
  if (g.evidence.empty()) return initial_.emplace(std::move(prior));  // knowledge that only mentions evidence
  return initial_.emplace(locationMarginals(g, prior));
}

GlobalBelief Compiler::locationMarginals(const logic::GroundProgram& g, const GlobalBelief& like) {
  const auto& w = world_;
  backend_->prepare(g);
  InferenceResult result = backend_->marginals({}, true);
  GlobalBelief post = like;
  for (size_t i = 0; i < w.objects.size(); ++i) {
    const auto& domain = w.objects[i].placements;
    double total = 0;
    for (size_t k = 0; k < domain.size(); ++k) {
      int qi = findQuery(g, atAtom(w, static_cast<int>(i), domain[k]));
      // a location the program proves impossible is not grounded as a query
      post.perObject[i][k] = qi < 0 ? 0.0 : result.marginals.at(qi).probability;
      total += post.perObject[i][k];
    }
    if (!(total > 0)) throw ModelError("compiler: the posterior of '" + w.objects[i].name + "' vanished");
    for (double& p : post.perObject[i]) p /= total;  // removes rounding drift only
  }
  return post;
}

GlobalBelief Compiler::posterior(const GlobalBelief& prior, const std::vector<Observation>& observations) {
  if (observations.empty()) return prior;
  const auto& w = world_;
  for (const auto& ob : observations)
    if (ob.object < 0 || ob.object >= static_cast<int>(w.objects.size()) || ob.robotPlacement < 0 ||
        ob.robotPlacement >= static_cast<int>(w.placements.size()))
      throw ModelError("compiler: observation refers to a nonexistent object or placement");
  std::ostringstream text;
  writeKnowledgeBase(text, w, false);
  writeBelief(text, w, prior);
  writeObservations(text, w, observations);
  writeLocationQueries(text, w);
  return locationMarginals(groundProgramText(text.str(), "<belief update>", w), prior);
}

}  // namespace semap::compile
