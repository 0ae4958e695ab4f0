// The fitness and success rules (worker/fitness.h) on synthetic sensor traces, without a simulation.
#include "worker/fitness.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace chainlab
