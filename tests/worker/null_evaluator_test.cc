// Tests of worker/null_evaluator.h: the synthetic results of `chainlab worker --null`.
#include "worker/null_evaluator.h"

#include <gtest/gtest.h>

#include "common/genome.h"
#include "common/result_rules.h"
#include "common/rng.h"
#include "tests/proto/wire_items.h"

namespace chainlab {
namespace {

using testing::QuadrupedItem;
using testing::RandomQuadruped;

TEST(NullEvaluation, DeterministicWithFitnessInRange) {
  int successes = 0;
  for (std::uint64_t seed = 0; seed < 3000; ++seed) {
    wire::EvaluationItem item = QuadrupedItem(0);
    const Genome genome = RandomQuadruped(seed);
    item.mutable_genome()->Assign(genome.genes().begin(), genome.genes().end());
    item.set_steps(150);
    const EvaluationResult a = NullEvaluation(item);
    const EvaluationResult b = NullEvaluation(item);
    ASSERT_EQ(a.fitness, b.fitness);
    ASSERT_EQ(a.success, b.success);
    ASSERT_GE(a.fitness, 0.0);
    ASSERT_LE(a.fitness, 2.0);
    ASSERT_EQ(a.success, a.fitness > kSuccessFitness) << "a success scores above 1.825, nothing else does";
    ASSERT_EQ(a.steps_simulated, 150);
    ASSERT_FALSE(CheckResult(a, 150).has_value()) << "a null result keeps the result rules";

    successes += a.success;
  }
  EXPECT_LT(successes, 30);  // about one in a thousand
  wire::EvaluationItem x = QuadrupedItem(209);
  wire::EvaluationItem y = x;
  y.set_genome(0, y.genome(0) + 1e-9);
  EXPECT_NE(NullEvaluation(x).fitness, NullEvaluation(y).fitness);
  wire::EvaluationItem z = x;
  z.set_target_distance(x.target_distance() + 0.01);
  EXPECT_NE(NullEvaluation(x).fitness, NullEvaluation(z).fitness);
}

}  // namespace
}  // namespace chainlab
