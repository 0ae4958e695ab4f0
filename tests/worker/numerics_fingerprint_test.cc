// Tests of worker/numerics_fingerprint.h: the fingerprint is a pure function of this process's
// arithmetic (the same on every call), and it sees the numbers it hashes: the reference evaluations
// are not trivial (the robot moves, the sensors change). Whether it tells CPU kinds apart is tested
// with real processes in tests/integration/numerics_test.cc (an unpinned worker on a CPU with FMA).
#include "worker/numerics_fingerprint.h"

#include <gtest/gtest.h>

#include "worker/evaluate.h"

namespace chainlab {
namespace {

TEST(NumericsFingerprint, IsSixteenHexDigitsAndTheSameOnEveryCall) {
  auto first = NumericsFingerprint();
  ASSERT_TRUE(first.ok()) << first.status().message();
  EXPECT_EQ(first.value().size(), 16u);
  EXPECT_EQ(first.value().find_first_not_of("0123456789abcdef"), std::string::npos);
  auto second = NumericsFingerprint();
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second.value(), first.value());
}

TEST(NumericsFingerprint, TheReferenceEvaluationsMoveTheRobotForEveryStep) {
  for (Morphology morphology : {Morphology::kQuadruped, Morphology::kHexapod}) {
    const EvaluationInput input = NumericsReferenceInput(morphology);
    Trace trace;
    SimulationOptions options;
    options.trace = &trace;
    auto result = Evaluate(input, options);
    ASSERT_TRUE(result.ok()) << result.status().message();
    // Every step is hashed (no early stop cuts the reference short), and the body moves.
    EXPECT_EQ(result.value().steps_simulated, kNumericsReferenceSteps);
    EXPECT_FALSE(result.value().exploded);
    EXPECT_NE(trace.rows.front().poses[0].position[0], trace.rows.back().poses[0].position[0]);
  }
}

}  // namespace
}  // namespace chainlab
