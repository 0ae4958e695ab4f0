// The sensors (worker/sensors.h, RobotWorld::ReadSensors) at known poses: the distance formula, and
// the readings of a freshly built world computed by hand from the RobotModel's rest positions.
#include "worker/sensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <tuple>

#include "worker/ode_runtime.h"
#include "worker/robot_model.h"
#include "worker/robot_world.h"

namespace chainlab {
namespace {

double Distance(Vec3 a, Vec3 b) {
  const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

Vec3 TargetCentre(const RobotModel& model, double d) {
  return {model.target_x_at_zero + d, 0.0, model.target_size.z / 2};
}

TEST(DistanceSensor, IsOneMinusRangeFractionClampedAtZero) {
  EXPECT_DOUBLE_EQ(DistanceSensor(0.0), 1.0);
  EXPECT_DOUBLE_EQ(DistanceSensor(2.5), 0.5);
  EXPECT_DOUBLE_EQ(DistanceSensor(1.0), 0.8);
  EXPECT_DOUBLE_EQ(DistanceSensor(5.0), 0.0);
  EXPECT_DOUBLE_EQ(DistanceSensor(7.0), 0.0);
  EXPECT_DOUBLE_EQ(DistanceSensor(1e9), 0.0);
}

class FreshWorldSensors : public ::testing::TestWithParam<std::tuple<Morphology, double>> {
 protected:
  void SetUp() override { ASSERT_TRUE(InitOde().ok()) << InitOde().message(); }
};

TEST_P(FreshWorldSensors, DistancesMatchHandComputationFromRestPose) {
  const auto [morphology, d] = GetParam();
  const RobotModel& model = RobotModelFor(morphology);
  RobotWorld world(model, d, TouchRule::kTargetOnly);
  const SensorValues s = world.ReadSensors();

  const Vec3 target = TargetCentre(model, d);
  const Vec3 left = model.parts[model.left_tip].centre;
  const Vec3 right = model.parts[model.right_tip].centre;
  const Vec3 body = model.parts[model.main_body].centre;
  const Vec3 back{body.x + model.back_sensor_local.x, body.y + model.back_sensor_local.y,
                  body.z + model.back_sensor_local.z};
  const double r_left = Distance(left, target), r_right = Distance(right, target);
  const double r_back = Distance(back, target);
  EXPECT_NEAR(s[kDistanceLeft], 1.0 - r_left / 5.0, 1e-9);
  EXPECT_NEAR(s[kDistanceRight], 1.0 - r_right / 5.0, 1e-9);
  EXPECT_NEAR(s[kDistanceBack], 1.0 - r_back / 5.0, 1e-9);
  // The pincers are mirror images about the centre line.
  EXPECT_NEAR(s[kDistanceLeft], s[kDistanceRight], 1e-12);
  // Every reading is in range, and the target is within 5 m of each sensor here.
  EXPECT_GT(s[kDistanceLeft], 0.0);
  EXPECT_GT(s[kDistanceBack], 0.0);
  std::cout << MorphologyName(morphology) << " d=" << d << ": D_left " << s[kDistanceLeft] << ", D_right "
            << s[kDistanceRight] << ", D_back " << s[kDistanceBack] << "\n";
}

TEST_P(FreshWorldSensors, TouchIsZeroBeforeAnyStep) {
  const auto [morphology, d] = GetParam();
  RobotWorld world(RobotModelFor(morphology), d, TouchRule::kAnyObject);
  const SensorValues s = world.ReadSensors();
  EXPECT_EQ(s[kTouchLeft], 0.0);
  EXPECT_EQ(s[kTouchRight], 0.0);
}

TEST_P(FreshWorldSensors, ClawRotationAtRestIsNormalisedZeroAngle) {
  const auto [morphology, d] = GetParam();
  const RobotModel& model = RobotModelFor(morphology);
  RobotWorld world(model, d, TouchRule::kTargetOnly);
  const JointSpec& base = model.joints[model.claw_base_joint];
  EXPECT_NEAR(world.ReadSensors()[kClawRotation], (0.0 - base.lo) / (base.hi - base.lo), 1e-9);
  EXPECT_NEAR(world.ReadSensors()[kClawRotation], 1.0 / 121.0, 1e-9);  // range -1 .. 120 degrees
}

INSTANTIATE_TEST_SUITE_P(AtRest, FreshWorldSensors,
                         ::testing::Combine(::testing::Values(Morphology::kQuadruped, Morphology::kHexapod),
                                            ::testing::Values(0.0, 1.5)),
                         [](const auto& info) {
                           const double d = std::get<1>(info.param);
                           return std::string(MorphologyName(std::get<0>(info.param))) + "_d" +
                                  std::to_string(static_cast<int>(d)) + "_" +
                                  std::to_string(static_cast<int>(10 * d) % 10);
                         });

TEST(FreshWorldSensors, CloserTargetReadsHigher) {
  ASSERT_TRUE(InitOde().ok());
  const RobotModel& model = RobotModelFor(Morphology::kQuadruped);
  RobotWorld near(model, 0.0, TouchRule::kTargetOnly);
  RobotWorld far(model, 1.5, TouchRule::kTargetOnly);
  EXPECT_GT(near.ReadSensors()[kDistanceLeft], far.ReadSensors()[kDistanceLeft]);
  EXPECT_GT(near.ReadSensors()[kDistanceBack], far.ReadSensors()[kDistanceBack]);
}

TEST(FreshWorldSensors, AllDistancesReadZeroAtTenMetres) {
  ASSERT_TRUE(InitOde().ok());
  for (Morphology m : {Morphology::kQuadruped, Morphology::kHexapod}) {
    RobotWorld world(RobotModelFor(m), 10.0, TouchRule::kTargetOnly);
    const SensorValues s = world.ReadSensors();
    EXPECT_EQ(s[kDistanceLeft], 0.0) << MorphologyName(m);
    EXPECT_EQ(s[kDistanceRight], 0.0) << MorphologyName(m);
    EXPECT_EQ(s[kDistanceBack], 0.0) << MorphologyName(m);
  }
}

// Touch: after one step with a tip pushed into the ground or into the target. The target-only rule
// (the default) fires for the target alone; the any-object rule for the ground too.
SensorValues TouchAfterPlacingTip(TouchRule rule, bool into_target, bool left) {
  const RobotModel& model = RobotModelFor(Morphology::kQuadruped);
  RobotWorld world(model, 0.0, rule);
  const int tip = left ? model.left_tip : model.right_tip;
  const Vec3 target = TargetCentre(model, 0.0);
  if (into_target) {
    // The tip's centre just inside the target's side face that faces it.
    const double side = left ? 1.0 : -1.0;
    dBodySetPosition(world.body(tip), target.x, side * (model.target_size.y / 2 + 0.05), 1.0);
  } else {
    const Vec3 c = model.parts[tip].centre;
    dBodySetPosition(world.body(tip), c.x + 1.0, c.y, 0.05);  // half sunk into the ground
  }
  world.Step();
  return world.ReadSensors();
}

TEST(TouchSensors, TargetOnlyRuleFiresForTheTargetAlone) {
  ASSERT_TRUE(InitOde().ok());
  for (bool left : {true, false}) {
    const SensorValues on_target = TouchAfterPlacingTip(TouchRule::kTargetOnly, true, left);
    EXPECT_EQ(on_target[left ? kTouchLeft : kTouchRight], 1.0) << (left ? "left" : "right");
    EXPECT_EQ(on_target[left ? kTouchRight : kTouchLeft], 0.0) << (left ? "left" : "right");
    const SensorValues on_ground = TouchAfterPlacingTip(TouchRule::kTargetOnly, false, left);
    EXPECT_EQ(on_ground[kTouchLeft], 0.0);
    EXPECT_EQ(on_ground[kTouchRight], 0.0);
  }
}

TEST(TouchSensors, AnyObjectRuleFiresForTheGroundToo) {
  ASSERT_TRUE(InitOde().ok());
  for (bool left : {true, false}) {
    const SensorValues on_ground = TouchAfterPlacingTip(TouchRule::kAnyObject, false, left);
    EXPECT_EQ(on_ground[left ? kTouchLeft : kTouchRight], 1.0) << (left ? "left" : "right");
    EXPECT_EQ(on_ground[left ? kTouchRight : kTouchLeft], 0.0) << (left ? "left" : "right");
    const SensorValues on_target = TouchAfterPlacingTip(TouchRule::kAnyObject, true, left);
    EXPECT_EQ(on_target[left ? kTouchLeft : kTouchRight], 1.0) << (left ? "left" : "right");
  }
}

TEST(TouchSensors, ClearedByAStepWithoutContact) {
  ASSERT_TRUE(InitOde().ok());
  const RobotModel& model = RobotModelFor(Morphology::kQuadruped);
  RobotWorld world(model, 0.0, TouchRule::kTargetOnly);
  const Vec3 target = TargetCentre(model, 0.0);
  dBodySetPosition(world.body(model.left_tip), target.x, model.target_size.y / 2 + 0.05, 1.0);
  world.Step();
  ASSERT_EQ(world.ReadSensors()[kTouchLeft], 1.0);
  // Put it back where it was, clear of the target.
  const Vec3 c = model.parts[model.left_tip].centre;
  dBodySetPosition(world.body(model.left_tip), c.x, c.y, c.z);
  dBodySetLinearVel(world.body(model.left_tip), 0, 0, 0);
  world.Step();
  EXPECT_EQ(world.ReadSensors()[kTouchLeft], 0.0);
}

}  // namespace
}  // namespace chainlab
