// Tests of master/cpu_bound.h: what a result's CPU seconds may count.
#include "master/cpu_bound.h"

#include <gtest/gtest.h>

#include <limits>

namespace chainlab {
namespace {

TEST(CpuBound, BeforeLearningAClaimIsBoundedByTheStepsAtTheDefaultRate) {
  CpuBound bound;
  EXPECT_DOUBLE_EQ(bound.Clamp(1e9, 100), 100 * kMaxCpuPerStep) << "an absurd claim counts 1 s for 100 steps";
  EXPECT_DOUBLE_EQ(bound.Clamp(0.009, 100), 0.009);
  EXPECT_DOUBLE_EQ(bound.Clamp(-5, 100), 0);
  EXPECT_DOUBLE_EQ(bound.Clamp(std::numeric_limits<double>::quiet_NaN(), 100), 0);
  EXPECT_DOUBLE_EQ(bound.Clamp(1e9, 0), kMaxCpuPerStep) << "a result of no step counts as one";
}

TEST(CpuBound, AfterLearningAClaimIsWithinTheMarginOfTheConfirmedMedianEitherWay) {
  CpuBound bound;
  for (std::size_t i = 0; i < kCpuLearnMin; ++i) bound.Learn(100 * 90e-6, 100);  // 90 µs per step
  EXPECT_NEAR(bound.high(), 90e-6 * kCpuMargin, 1e-12);
  EXPECT_NEAR(bound.low(), 90e-6 / kCpuMargin, 1e-12);
  EXPECT_NEAR(bound.Clamp(1e9, 1000), 1000 * 90e-6 * kCpuMargin, 1e-9);
  EXPECT_NEAR(bound.Clamp(0, 1000), 1000 * 90e-6 / kCpuMargin, 1e-12) << "a claim of nothing prolongs a run less";
  EXPECT_NEAR(bound.Clamp(0.2, 1000), 0.2, 1e-12) << "a slower honest machine (200 µs) counts in full";
}

TEST(CpuBound, ALearnedRateNeverExceedsTheDefaultBound) {
  CpuBound bound;
  for (std::size_t i = 0; i < kCpuLearnWindow; ++i) bound.Learn(1e6, 10);
  EXPECT_DOUBLE_EQ(bound.high(), kMaxCpuPerStep);
}

}  // namespace
}  // namespace chainlab
