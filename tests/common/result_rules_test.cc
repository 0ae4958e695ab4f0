// Tests of common/result_rules.h: each rule refuses what it should and names the numbers; a result
// that keeps every rule passes. (That honest evaluations keep them is pinned where they are made:
// tests/worker/evaluate_random_genomes_test.cc and fitness_test.cc.)
#include "common/result_rules.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

namespace chainlab {
namespace {

EvaluationResult Plain(int steps = 100) {
  EvaluationResult r;
  r.fitness = 0.4;
  r.first_success_step = -1;
  r.steps_simulated = steps;
  r.cpu_seconds = 0.01;
  return r;
}

EvaluationResult Succeeding() {
  EvaluationResult r = Plain();
  r.fitness = 1.9;
  r.success = true;
  r.first_success_step = 42;
  return r;
}

// The rule `r` breaks, or "none".
std::string Broken(const EvaluationResult& r, int steps = 100) {
  auto v = CheckResult(r, steps);
  return v ? std::string(ResultRuleName(v->rule)) : "none";
}

TEST(CheckResult, PlainSucceedingEarlyStoppedAndExplodedResultsPass) {
  EXPECT_EQ(Broken(Plain()), "none");
  EXPECT_EQ(Broken(Succeeding()), "none");
  EvaluationResult still = Plain(80);
  still.early_stopped = true;
  EXPECT_EQ(Broken(still), "none");
  EvaluationResult blown = Plain(7);
  blown.fitness = 0;
  blown.exploded = true;
  blown.explosion = "body 3 faster than 100 m/s";
  EXPECT_EQ(Broken(blown), "none");
  blown.steps_simulated = 0;  // an ODE error in the very first step
  EXPECT_EQ(Broken(blown), "none");
}

TEST(CheckResult, FitnessMustBeFiniteInZeroToTwo) {
  for (double f : {-0.1, 2.0000001, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EvaluationResult r = Plain();
    r.fitness = f;
    EXPECT_EQ(Broken(r), "fitness_range") << f;
  }
}

TEST(CheckResult, SuccessExactlyAboveTheSuccessFitness) {
  EvaluationResult low = Succeeding();
  low.fitness = 1.5;  // a success below 1.825
  EXPECT_EQ(Broken(low), "success_threshold");
  EvaluationResult high = Plain();
  high.fitness = 1.9;  // above 1.825 without a success
  EXPECT_EQ(Broken(high), "success_threshold");
  EvaluationResult edge = Plain();
  edge.fitness = kSuccessFitness;  // the one value both ways
  EXPECT_EQ(Broken(edge), "none");
  edge = Succeeding();
  edge.fitness = kSuccessFitness;
  EXPECT_EQ(Broken(edge), "none");
}

TEST(CheckResult, TheFirstSuccessStepIsOneOfTheStepsSimulated) {
  EvaluationResult after = Succeeding();
  after.first_success_step = 150;  // after the last step
  EXPECT_EQ(Broken(after), "first_success_step");
  EXPECT_NE(CheckResult(after, 100)->detail.find("150"), std::string::npos);
  after.first_success_step = 100;  // one past the last (0-based)
  EXPECT_EQ(Broken(after), "first_success_step");
  after.first_success_step = -1;
  EXPECT_EQ(Broken(after), "first_success_step");
  EvaluationResult none = Plain();
  none.first_success_step = 3;  // a step without a success
  EXPECT_EQ(Broken(none), "first_success_step");
}

TEST(CheckResult, StepsWithinWhatWasAskedAndAllOfThemUnlessStopped) {
  EXPECT_EQ(Broken(Plain(101)), "steps_simulated");
  EXPECT_EQ(Broken(Plain(0)), "steps_simulated");
  EXPECT_EQ(Broken(Plain(60)), "steps_simulated") << "fewer steps without a reason";
}

TEST(CheckResult, AnEarlyStopNeedsStillStepsAndNoSuccess) {
  EvaluationResult r = Plain(ModelParameters{}.still_window_steps);
  r.early_stopped = true;
  EXPECT_EQ(Broken(r), "early_stop");
  r = Succeeding();
  r.early_stopped = true;
  r.steps_simulated = 90;
  EXPECT_EQ(Broken(r), "early_stop");
}

TEST(CheckResult, TheVariantsModelSetsTheEarlyStopWindowAndTheFitnessForm) {
  ModelParameters longer;
  longer.still_window_steps = 80;
  EvaluationResult r = Plain(70);
  r.early_stopped = true;
  EXPECT_FALSE(CheckResult(r, 100).has_value()) << "70 still steps are past the default 50";
  ASSERT_TRUE(CheckResult(r, 100, longer).has_value()) << "but not past the variant's 80";
  EXPECT_EQ(ResultRuleName(CheckResult(r, 100, longer)->rule), "early_stop");
  // Eqn 3 as printed: a fitness above 1.825 without a success is honest there, not under the default.
  EvaluationResult high = Plain();
  high.fitness = 1.9;
  ModelParameters eqn3;
  eqn3.fitness_form = FitnessForm::kEqn3;
  EXPECT_TRUE(CheckResult(high, 100).has_value());
  EXPECT_FALSE(CheckResult(high, 100, eqn3).has_value());
  EvaluationResult low = Succeeding();
  low.fitness = 1.5;
  EXPECT_TRUE(CheckResult(low, 100, eqn3).has_value()) << "a success still scores above 1.825";
}

TEST(CheckResult, AnExplosionScoresZeroAndSaysWhat) {
  EvaluationResult r = Plain(7);
  r.exploded = true;
  r.explosion = "NaN";
  EXPECT_EQ(Broken(r), "explosion") << "fitness 0.4 after an explosion";
  r.fitness = 0;
  r.explosion = "";
  EXPECT_EQ(Broken(r), "explosion");
  EvaluationResult quiet = Plain();
  quiet.explosion = "made up";
  EXPECT_EQ(Broken(quiet), "explosion");
}

TEST(CheckResult, MeasurementsAreFinite) {
  EvaluationResult r = Plain();
  r.cpu_seconds = -1;
  EXPECT_EQ(Broken(r), "measurements");
  r = Plain();
  r.displacement = std::nan("");
  EXPECT_EQ(Broken(r), "measurements");
  r = Plain();
  r.ode_messages = -5;
  EXPECT_EQ(Broken(r), "measurements");
}

TEST(ResultRuleName, EveryRuleHasItsOwnName) {
  std::set<std::string_view> names;
  for (int i = 0; i < kResultRuleCount; ++i) names.insert(ResultRuleName(static_cast<ResultRule>(i)));
  EXPECT_EQ(static_cast<int>(names.size()), kResultRuleCount);
  EXPECT_EQ(names.count("?"), 0u);
}

}  // namespace
}  // namespace chainlab
