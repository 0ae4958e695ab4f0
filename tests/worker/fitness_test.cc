// The fitness and success rules (worker/fitness.h) on synthetic sensor traces, without a simulation.
#include "worker/fitness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace chainlab {
namespace {

// Sensor values in the rulings' order, named: touch left/right, distance left/right/back.
SensorValues Sensors(double touch_left, double touch_right, double d_left, double d_right, double d_back) {
  SensorValues s{};
  s[kTouchLeft] = touch_left;
  s[kTouchRight] = touch_right;
  s[kDistanceLeft] = d_left;
  s[kDistanceRight] = d_right;
  s[kClawRotation] = 0.3;  // never part of the score
  s[kDistanceBack] = d_back;
  return s;
}

FitnessTracker Track(const std::vector<SensorValues>& trace) {
  FitnessTracker tracker;
  for (std::size_t k = 0; k < trace.size(); ++k) tracker.Observe(trace[k], static_cast<int>(k));
  return tracker;
}

TEST(StepScore, NoTouchIsProductOfTipDistances) {
  EXPECT_DOUBLE_EQ(StepScore(Sensors(0, 0, 0.6, 0.7, 0.9)), 0.6 * 0.7);
  EXPECT_DOUBLE_EQ(StepScore(Sensors(0, 0, 0.0, 0.7, 0.9)), 0.0);
  EXPECT_DOUBLE_EQ(StepScore(Sensors(0, 0, 1.0, 1.0, 0.2)), 1.0);
}

TEST(StepScore, OneTipTouchingIsStillTheProduct) {
  EXPECT_DOUBLE_EQ(StepScore(Sensors(1, 0, 0.6, 0.7, 0.9)), 0.6 * 0.7);
  EXPECT_DOUBLE_EQ(StepScore(Sensors(0, 1, 0.6, 0.7, 0.9)), 0.6 * 0.7);
  EXPECT_FALSE(BothTipsTouch(Sensors(1, 0, 0.6, 0.7, 0.9)));
  EXPECT_FALSE(BothTipsTouch(Sensors(0, 1, 0.6, 0.7, 0.9)));
}

TEST(StepScore, BothTouchingIsOnePlusBackDistance) {
  EXPECT_DOUBLE_EQ(StepScore(Sensors(1, 1, 0.6, 0.7, 0.9)), 1.9);
  EXPECT_DOUBLE_EQ(StepScore(Sensors(1, 1, 0.6, 0.7, 0.0)), 1.0);
  EXPECT_TRUE(BothTipsTouch(Sensors(1, 1, 0.6, 0.7, 0.0)));
}

TEST(StepSucceeds, NeedsBothTouchesAndBackDistanceAboveThreshold) {
  EXPECT_TRUE(StepSucceeds(Sensors(1, 1, 0.5, 0.5, 0.83)));
  EXPECT_FALSE(StepSucceeds(Sensors(1, 1, 0.5, 0.5, 0.82)));
  EXPECT_FALSE(StepSucceeds(Sensors(1, 1, 0.5, 0.5, 0.825)));  // strictly greater
  EXPECT_FALSE(StepSucceeds(Sensors(1, 0, 0.5, 0.5, 0.95)));
  EXPECT_FALSE(StepSucceeds(Sensors(0, 1, 0.5, 0.5, 0.95)));
  EXPECT_FALSE(StepSucceeds(Sensors(0, 0, 0.5, 0.5, 0.95)));
  EXPECT_DOUBLE_EQ(kSuccessBackDistance, 0.825);
}

TEST(FitnessTracker, EmptyTraceScoresZeroWithoutSuccess) {
  const FitnessTracker tracker;
  EXPECT_EQ(tracker.fitness(), 0.0);
  EXPECT_FALSE(tracker.success());
  EXPECT_EQ(tracker.first_success_step(), -1);
}

TEST(FitnessTracker, NoTouchFitnessIsMaxProductOverSteps) {
  const FitnessTracker t = Track({Sensors(0, 0, 0.2, 0.5, 0.9), Sensors(0, 0, 0.8, 0.75, 0.9),
                                  Sensors(0, 0, 0.5, 0.5, 0.99), Sensors(1, 0, 0.1, 0.1, 0.99)});
  EXPECT_DOUBLE_EQ(t.fitness(), 0.8 * 0.75);
  EXPECT_FALSE(t.success());
  EXPECT_EQ(t.first_success_step(), -1);
}

TEST(FitnessTracker, OneTipTouchingOnlyStaysOnProductBranch) {
  // D_back is high all along, but only one tip ever touches at a time.
  const FitnessTracker t =
      Track({Sensors(1, 0, 0.4, 0.5, 0.95), Sensors(0, 1, 0.6, 0.5, 0.95), Sensors(1, 0, 0.3, 0.3, 0.95)});
  EXPECT_DOUBLE_EQ(t.fitness(), 0.6 * 0.5);
  EXPECT_LT(t.fitness(), 1.0);
  EXPECT_FALSE(t.success());
}

TEST(FitnessTracker, TouchAndHighBackDistanceAtDifferentStepsIsNoSuccess) {
  const FitnessTracker t = Track({Sensors(1, 1, 0.9, 0.9, 0.5),    // touching, back too far
                                  Sensors(0, 0, 0.9, 0.9, 0.95),   // back close, not touching
                                  Sensors(1, 0, 0.9, 0.9, 0.95),   // back close, one tip
                                  Sensors(1, 1, 0.9, 0.9, 0.8)});  // touching, back too far
  EXPECT_FALSE(t.success());
  EXPECT_EQ(t.first_success_step(), -1);
  EXPECT_DOUBLE_EQ(t.fitness(), 1.8);
}

TEST(FitnessTracker, FirstSuccessStepIsTheFirstSucceedingStep) {
  const FitnessTracker t =
      Track({Sensors(0, 0, 0.5, 0.5, 0.5), Sensors(1, 1, 0.5, 0.5, 0.7), Sensors(1, 1, 0.5, 0.5, 0.85),
             Sensors(1, 1, 0.5, 0.5, 0.95), Sensors(1, 1, 0.5, 0.5, 0.9)});
  EXPECT_TRUE(t.success());
  EXPECT_EQ(t.first_success_step(), 2);
  EXPECT_DOUBLE_EQ(t.fitness(), 1.95);  // the max, not the score of the first success
}

TEST(FitnessTracker, UsesTheStepNumberItIsGiven) {
  FitnessTracker t;
  t.Observe(Sensors(0, 0, 0.5, 0.5, 0.5), 40);
  t.Observe(Sensors(1, 1, 0.5, 0.5, 0.9), 41);
  t.Observe(Sensors(1, 1, 0.5, 0.5, 0.9), 42);
  EXPECT_EQ(t.first_success_step(), 41);
}

TEST(FitnessTracker, MixedBranchesTakeTheMax) {
  // A high product first, a barely touching step later: 1 + 0.05 beats 0.9 * 0.95.
  const FitnessTracker a =
      Track({Sensors(0, 0, 0.9, 0.95, 0.3), Sensors(1, 1, 0.1, 0.1, 0.05), Sensors(0, 0, 0.6, 0.6, 0.3)});
  EXPECT_DOUBLE_EQ(a.fitness(), 1.05);
  // Touching first and then losing the grip keeps the touching score.
  const FitnessTracker b =
      Track({Sensors(1, 1, 0.9, 0.9, 0.4), Sensors(0, 0, 0.99, 0.99, 0.9), Sensors(1, 1, 0.9, 0.9, 0.2)});
  EXPECT_DOUBLE_EQ(b.fitness(), 1.4);
  EXPECT_FALSE(b.success());
}

// The derivation in common/result_rules.h, on many random traces and on the boundary: a tracker
// succeeds exactly when its fitness is above kSuccessFitness (allowing equality both ways), and its
// fitness stays in [kFitnessMin, kFitnessMax].
TEST(FitnessTracker, SucceedsExactlyWhenTheFitnessIsAboveTheSuccessFitness) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int successes = 0, failures_above_one = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    FitnessTracker t;
    const int steps = 1 + static_cast<int>(random() % 20);
    for (int k = 0; k < steps; ++k) {
      const bool touch = random() % 3 == 0;
      // Back distances near the threshold half of the time.
      const double back = random() % 2 ? kSuccessBackDistance + (unit(random) - 0.5) * 1e-6 : unit(random);
      t.Observe(Sensors(touch, touch || random() % 2, unit(random), unit(random), back), k);
    }
    ASSERT_GE(t.fitness(), kFitnessMin);
    ASSERT_LE(t.fitness(), kFitnessMax);
    if (t.success()) ASSERT_GE(t.fitness(), kSuccessFitness) << "trial " << trial;
    else ASSERT_LE(t.fitness(), kSuccessFitness) << "trial " << trial;
    successes += t.success();
    failures_above_one += !t.success() && t.fitness() > 1.0;
  }
  EXPECT_GT(successes, 1000);
  EXPECT_GT(failures_above_one, 1000) << "touching without success must be common in the sample";
  // The closest doubles on either side of the back-distance threshold.
  const double just_above = std::nextafter(kSuccessBackDistance, 1.0);
  const double just_at = kSuccessBackDistance;
  EXPECT_TRUE(Track({Sensors(1, 1, 0.5, 0.5, just_above)}).success());
  EXPECT_GE(Track({Sensors(1, 1, 0.5, 0.5, just_above)}).fitness(), kSuccessFitness);
  EXPECT_FALSE(Track({Sensors(1, 1, 0.5, 0.5, just_at)}).success());
  EXPECT_LE(Track({Sensors(1, 1, 0.5, 0.5, just_at)}).fitness(), kSuccessFitness);
  // A step without both tips touching scores at most 1, far below.
  EXPECT_LE(Track({Sensors(1, 0, 1.0, 1.0, 1.0)}).fitness(), 1.0);
}

}  // namespace
}  // namespace chainlab
