// The guard's checks of a SolveResult against the solver contract
// (docs/plugin-guide.md, "Solvers"): the bounds and policy.numStates.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <optional>

#include "semap/core/error.hpp"
#include "semap/plugin/loader.hpp"
#include "two_state_model.hpp"

using namespace semap;
using ::testing::HasSubstr;

namespace {

/// Returns the one vector (2, 4) (worth 3 at b0 = (0.5, 0.5)) with the bounds
/// and numStates a test sets.
class BoundsSolver : public Solver {
 public:
  explicit BoundsSolver(bool declaresUpperBound) : declaresUpperBound_(declaresUpperBound) {}
  PluginInfo info() const override { return {"bounds", Category::Solver, "1.0", "reports what it is told"}; }
  Capabilities capabilities() const override {
    Capabilities c;
    c.upperBound = declaresUpperBound_;
    return c;
  }
  SolveResult solve(const pomdp::Model& model, const pomdp::Vector&, const pomdp::Termination&, uint64_t,
                    const ProgressCallback&) override {
    SolveResult r;
    r.status = pomdp::SolveStatus::Converged;
    pomdp::Vector v(model.numStates());
    for (int s = 0; s < model.numStates(); ++s) v[s] = 2.0 * (s + 1);
    r.policy.vectors.push_back({v, 0, {}});
    r.policy.numStates = numStates;
    r.lowerBound = lower;
    r.upperBound = upper;
    return r;
  }
  double lower = 3.0;
  std::optional<double> upper;
  int numStates = 0;

 private:
  bool declaresUpperBound_;
};

/// The PluginError message of solving test::twoStateModel() with `inner`, or "" when accepted.
std::string refusal(const std::shared_ptr<BoundsSolver>& inner) {
  const pomdp::Model m = test::twoStateModel();
  try {
    guard(std::shared_ptr<Solver>(inner))->solve(m, m.initialBelief, {}, 1);
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "bounds");
    return e.what();
  }
  return "";
}

}  // namespace

TEST(GuardContract, ALowerBoundThatIsThePolicysValueIsAccepted) {
  auto s = std::make_shared<BoundsSolver>(false);
  EXPECT_EQ(refusal(s), "");
  s->lower = 3.0 * (1 + 1e-9);  // rounding, not a different value
  EXPECT_EQ(refusal(s), "");
  s->numStates = 2;
  EXPECT_EQ(refusal(s), "");
}

TEST(GuardContract, ALowerBoundThatIsNotThePolicysValueIsRefused) {
  auto s = std::make_shared<BoundsSolver>(false);
  s->lower = 123;
  EXPECT_THAT(refusal(s), HasSubstr("plugin 'bounds': solve() returned lower bound 123, but its policy's value at "
                                    "the initial belief is 3 (lowerBound must be policy.value(initialBelief))"));
  s->lower = 3.0001;
  EXPECT_THAT(refusal(s), HasSubstr("lower bound 3.0001, but"));
}

TEST(GuardContract, AnUpperBoundIsRefusedFromASolverThatDoesNotDeclareIt) {
  auto s = std::make_shared<BoundsSolver>(false);
  s->upper = 5.0;
  EXPECT_THAT(refusal(s), HasSubstr("plugin 'bounds': solve() returned an upper bound (5) but does not declare the "
                                    "upperBound capability"));
  auto declares = std::make_shared<BoundsSolver>(true);
  declares->upper = 5.0;
  EXPECT_EQ(refusal(declares), "");
  declares->upper = std::nullopt;  // declaring it does not oblige one every time
  EXPECT_EQ(refusal(declares), "");
}

TEST(GuardContract, AnUpperBoundBelowTheLowerBoundOrNotFiniteIsRefused) {
  auto s = std::make_shared<BoundsSolver>(true);
  s->upper = -5.0;
  EXPECT_THAT(refusal(s), HasSubstr("solve() returned upper bound -5 below its lower bound 3"));
  s->upper = 3.0 * (1 - 1e-9);  // equal up to rounding: a converged solve
  EXPECT_EQ(refusal(s), "");
  s->upper = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(refusal(s), HasSubstr("solve() returned a non-finite upper bound"));
}

TEST(GuardContract, APolicyForAnotherNumberOfStatesIsRefused) {
  auto s = std::make_shared<BoundsSolver>(false);
  s->numStates = 5;
  EXPECT_THAT(refusal(s), HasSubstr("plugin 'bounds': solve() returned a policy with numStates = 5 for 2 states"));
}

TEST(GuardContract, AFailedSolveIsNotChecked) {
  // status Failed: nothing else is read (the command reports the message)
  class Fails : public BoundsSolver {
   public:
    Fails() : BoundsSolver(false) {}
    SolveResult solve(const pomdp::Model& m, const pomdp::Vector& b, const pomdp::Termination& t, uint64_t seed,
                      const ProgressCallback& p) override {
      SolveResult r = BoundsSolver::solve(m, b, t, seed, p);
      r.status = pomdp::SolveStatus::Failed;
      r.lowerBound = 123;
      return r;
    }
  };
  auto s = std::make_shared<Fails>();
  EXPECT_EQ(refusal(s), "");
}
