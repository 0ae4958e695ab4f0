// Evaluate() (worker/evaluate.h) over many random genomes: every evaluation ends with a finite
// fitness in [0, 2], a finite displacement and a step count in range; explosions are allowed but
// score 0 without success; each result keeps the master's result rules (common/result_rules.h).
// Apart from evaluate_test because it takes a while (label "slow").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>

#include "common/genome.h"
#include "common/result_rules.h"
#include "common/rng.h"

#include "worker/evaluate.h"
#include "worker/ode_runtime.h"

namespace chainlab {
namespace {

struct Tally {
  int evaluations = 0;
  int explosions = 0;
  int early_stops = 0;
  int successes = 0;
  int touching = 0;  // fitness >= 1: both tips touched at some step
  int with_ode_messages = 0;
  double best = 0;
  std::string first_explosion;
};

void EvaluateOne(Morphology m, std::uint64_t seed, double d, int steps, Tally& tally) {
  Rng rng(seed);
  EvaluationInput input;
  input.morphology = m;
  input.genome = RandomGenome(GenomeShape::For(m, NeuronLayout::kStandard), PaperRanges(), rng);
  input.target_distance = d;
  input.steps = steps;
  input.seed = seed;
  const auto evaluated = Evaluate(input);
  ASSERT_TRUE(evaluated.ok()) << evaluated.status().message();
  const EvaluationResult& r = evaluated.value();
  const std::string where =
      std::string(MorphologyName(m)) + " seed " + std::to_string(seed) + " d " + std::to_string(d);
  ASSERT_TRUE(std::isfinite(r.fitness)) << where;
  ASSERT_GE(r.fitness, 0.0) << where;
  ASSERT_LE(r.fitness, 2.0) << where;
  ASSERT_TRUE(std::isfinite(r.displacement)) << where;
  ASSERT_GE(r.steps_simulated, 1) << where;
  ASSERT_LE(r.steps_simulated, steps) << where;
  ASSERT_EQ(r.success, r.first_success_step >= 0) << where;
  if (r.success) {
    ASSERT_GT(r.fitness, 1.825) << where;
  }
  if (r.exploded) {
    ASSERT_EQ(r.fitness, 0.0) << where;
    ASSERT_FALSE(r.success) << where;
    ASSERT_FALSE(r.explosion.empty()) << where;
    if (tally.explosions++ == 0) tally.first_explosion = where + ": " + r.explosion;
  } else {
    ASSERT_TRUE(r.explosion.empty()) << where;
    // A robot's tips start within 5 m of a target at most 3 m further: the fitness is positive.
    ASSERT_GT(r.fitness, 0.0) << where;
  }
  if (r.steps_simulated < steps) {
    ASSERT_TRUE(r.exploded || r.early_stopped) << where;
  }
  // Every honest result keeps the rules the master checks (common/result_rules.h).
  if (auto broken = CheckResult(r, steps)) {
    FAIL() << where << ": breaks " << ResultRuleName(broken->rule) << ": " << broken->detail;
  }
  tally.early_stops += r.early_stopped;
  tally.successes += r.success;
  tally.touching += r.fitness >= 1.0;
  tally.with_ode_messages += r.ode_messages > 0;
  tally.best = std::max(tally.best, r.fitness);
  ++tally.evaluations;
}

void Report(const std::string& what, const Tally& t) {
  std::cout << what << ": " << t.evaluations << " evaluations, " << t.explosions << " explosions, " << t.early_stops
            << " early stops, " << t.touching << " with both tips touching, " << t.successes << " successes, "
            << t.with_ode_messages << " with ODE messages, best fitness " << t.best << "\n";
  if (!t.first_explosion.empty()) std::cout << "  first explosion: " << t.first_explosion << "\n";
  ::testing::Test::RecordProperty(what + "_explosions", t.explosions);
}

TEST(EvaluateRandomGenomes, ThousandQuadrupedGenomesAtThreeDistancesEndSanely) {
  ASSERT_TRUE(InitOde().ok());
  Tally tally;
  for (std::uint64_t seed = 0; seed < 1000; ++seed) {
    for (double d : {0.0, 1.5, 3.0}) {
      EvaluateOne(Morphology::kQuadruped, seed, d, 100, tally);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
  EXPECT_EQ(tally.evaluations, 3000);
  Report("quadruped", tally);
}

TEST(EvaluateRandomGenomes, TwoHundredHexapodGenomesEndSanely) {
  ASSERT_TRUE(InitOde().ok());
  Tally tally;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    for (double d : {0.0, 1.5, 3.0}) {
      EvaluateOne(Morphology::kHexapod, seed, d, 100, tally);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
  EXPECT_EQ(tally.evaluations, 600);
  Report("hexapod", tally);
}

}  // namespace
}  // namespace chainlab
