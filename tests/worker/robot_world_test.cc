// The ODE world of one evaluation (worker/robot_world.h): joint sign conventions, joint stops,
// body plan counts and masses, and the integrity (Explosion) and stillness checks.
#include "worker/robot_world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "worker/ode_runtime.h"
#include "worker/robot_model.h"

namespace chainlab {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
constexpr double kFarAway = 10.0;  // target distance that keeps the target out of the claw's way

class RobotWorldTest : public ::testing::TestWithParam<Morphology> {
 protected:
  void SetUp() override { ASSERT_TRUE(InitOde().ok()) << InitOde().message(); }
  const RobotModel& model() const { return RobotModelFor(GetParam()); }
};

// The sign conventions of docs/model.md (robot_world.cc refers to these tests as JointSigns*).
class JointSigns : public RobotWorldTest {};

// A world point in the main body's frame.
Vec3 InBodyFrame(const RobotWorld& world, int main_body, const dReal* p) {
  dVector3 local;
  dBodyGetPosRelPoint(world.body(main_body), p[0], p[1], p[2], local);
  return {local[0], local[1], local[2]};
}
Vec3 BodyInBodyFrame(const RobotWorld& world, int main_body, int body) {
  return InBodyFrame(world, main_body, dBodyGetPosition(world.body(body)));
}

// Drives joint `joint` toward `angle` and every other joint toward 0, for `steps` steps.
void DriveOne(RobotWorld& world, const RobotModel& model, int joint, double angle, int steps) {
  std::vector<double> desired(model.joints.size(), 0.0);
  desired[joint] = angle;
  for (int i = 0; i < steps; ++i) {
    world.DriveMotors(desired);
    world.Step();
  }
}

TEST_P(JointSigns, PositiveHipAngleSwingsFootForward) {
  const RobotModel& m = model();
  const Vec3 body_centre = m.parts[m.main_body].centre;
  int hips = 0;
  for (int j = 0; j < static_cast<int>(m.joints.size()); ++j) {
    const JointSpec& hip = m.joints[j];
    if (hip.kind != JointKind::kHip) continue;
    ++hips;
    const int foot = m.joints[j + 1].child;  // the knee follows its hip; its child is the lower leg
    ASSERT_EQ(m.joints[j + 1].kind, JointKind::kKnee);
    ASSERT_EQ(m.parts[foot].kind, PartKind::kLowerLeg);
    const double hip_x = hip.anchor.x - body_centre.x;  // the hip in the body frame
    for (double angle : {0.3, -0.3}) {
      RobotWorld world(m, kFarAway, TouchRule::kTargetOnly);
      DriveOne(world, m, j, angle, 200);
      ASSERT_FALSE(world.Explosion().has_value()) << *world.Explosion();
      const double forward = BodyInBodyFrame(world, m.main_body, foot).x - hip_x;
      EXPECT_NEAR(world.JointAngle(j), angle, 3 * kDegree) << hip.name;
      if (angle > 0) {
        EXPECT_GT(forward, 0.2) << hip.name << " at " << angle << " rad";
      } else {
        EXPECT_LT(forward, -0.2) << hip.name << " at " << angle << " rad";
      }
    }
  }
  EXPECT_EQ(hips, LegCount(GetParam()));
}

TEST_P(JointSigns, PositiveKneeAngleSwingsLowerLegForward) {
  const RobotModel& m = model();
  for (int j = 0; j < static_cast<int>(m.joints.size()); ++j) {
    const JointSpec& knee = m.joints[j];
    if (knee.kind != JointKind::kKnee) continue;
    RobotWorld world(m, kFarAway, TouchRule::kTargetOnly);
    DriveOne(world, m, j, 0.3, 200);
    // The lower leg's centre relative to the upper leg's, in the body frame.
    const Vec3 upper = BodyInBodyFrame(world, m.main_body, knee.parent);
    const Vec3 lower = BodyInBodyFrame(world, m.main_body, knee.child);
    EXPECT_NEAR(world.JointAngle(j), 0.3, 3 * kDegree) << knee.name;
    EXPECT_GT(lower.x - upper.x, 0.1) << knee.name;
  }
}

TEST_P(JointSigns, PositiveClawBaseAngleRaisesTheTips) {
  const RobotModel& m = model();
  RobotWorld world(m, kFarAway, TouchRule::kTargetOnly);
  const double left_z0 = BodyInBodyFrame(world, m.main_body, m.left_tip).z;
  const double right_z0 = BodyInBodyFrame(world, m.main_body, m.right_tip).z;
  DriveOne(world, m, m.claw_base_joint, 1.0, 200);
  ASSERT_FALSE(world.Explosion().has_value()) << *world.Explosion();
  EXPECT_NEAR(world.JointAngle(m.claw_base_joint), 1.0, 3 * kDegree);
  EXPECT_GT(BodyInBodyFrame(world, m.main_body, m.left_tip).z - left_z0, 0.3);
  EXPECT_GT(BodyInBodyFrame(world, m.main_body, m.right_tip).z - right_z0, 0.3);
}

// The joint of a claw part (arm or tip) by the part it moves.
int JointOfChild(const RobotModel& m, int child) {
  for (int j = 0; j < static_cast<int>(m.joints.size()); ++j) {
    if (m.joints[j].child == child) return j;
  }
  return -1;
}

TEST_P(JointSigns, NegativeClawArmAndTipAnglesClosePincers) {
  const RobotModel& m = model();
  const int left_arm = JointOfChild(m, m.left_arm), right_arm = JointOfChild(m, m.right_arm);
  const int left_tip = JointOfChild(m, m.left_tip), right_tip = JointOfChild(m, m.right_tip);
  ASSERT_EQ(m.joints[left_arm].kind, JointKind::kClawArm);
  ASSERT_EQ(m.joints[right_arm].kind, JointKind::kClawArm);
  ASSERT_EQ(m.joints[left_tip].kind, JointKind::kClawTip);
  ASSERT_EQ(m.joints[right_tip].kind, JointKind::kClawTip);
  struct Case {
    int joint;
    int tip;
    double sign;  // expected direction of the tip's y: -1 left (toward -y), +1 right
  };
  for (const Case& c : {Case{left_arm, m.left_tip, -1}, Case{right_arm, m.right_tip, +1},
                        Case{left_tip, m.left_tip, -1}, Case{right_tip, m.right_tip, +1}}) {
    RobotWorld world(m, kFarAway, TouchRule::kTargetOnly);
    const double y0 = BodyInBodyFrame(world, m.main_body, c.tip).y;
    DriveOne(world, m, c.joint, -0.5, 200);
    ASSERT_FALSE(world.Explosion().has_value()) << *world.Explosion();
    EXPECT_NEAR(world.JointAngle(c.joint), -0.5, 3 * kDegree) << m.joints[c.joint].name;
    const double moved = BodyInBodyFrame(world, m.main_body, c.tip).y - y0;
    EXPECT_GT(c.sign * moved, 0.1) << m.joints[c.joint].name << " moved its tip by " << moved << " in y";
  }
}

TEST_P(RobotWorldTest, JointsStayWithinStopsWhenDrivenHard) {
  const RobotModel& m = model();
  const int n = static_cast<int>(m.joints.size());
  RobotWorld world(m, kFarAway, TouchRule::kTargetOnly);
  std::vector<double> beyond_hi(n), beyond_lo(n);
  for (int j = 0; j < n; ++j) {
    beyond_hi[j] = m.joints[j].hi + 2.0;
    beyond_lo[j] = m.joints[j].lo - 2.0;
  }
  std::vector<double> max_angle(n, -1e9), min_angle(n, 1e9);
  for (const auto* desired : {&beyond_hi, &beyond_lo, &beyond_hi}) {
    for (int step = 0; step < 300; ++step) {
      world.DriveMotors(*desired);
      world.Step();
      ASSERT_FALSE(world.Explosion().has_value()) << step << ": " << *world.Explosion();
      for (int j = 0; j < n; ++j) {
        max_angle[j] = std::max(max_angle[j], world.JointAngle(j));
        min_angle[j] = std::min(min_angle[j], world.JointAngle(j));
      }
    }
  }
  double worst = 0;
  std::string worst_joint;
  for (int j = 0; j < n; ++j) {
    const JointSpec& spec = m.joints[j];
    const double excursion = std::max(max_angle[j] - spec.hi, spec.lo - min_angle[j]);
    if (excursion > worst) {
      worst = excursion;
      worst_joint = spec.name + (max_angle[j] - spec.hi > spec.lo - min_angle[j] ? " (hi)" : " (lo)");
    }
    EXPECT_LE(max_angle[j], spec.hi + 3 * kDegree) << spec.name;
    EXPECT_GE(min_angle[j], spec.lo - 3 * kDegree) << spec.name;
    // And the stops are reached: the joint was driven across its whole range.
    EXPECT_GT(max_angle[j], spec.hi - 3 * kDegree) << spec.name;
    EXPECT_LT(min_angle[j], spec.lo + 3 * kDegree) << spec.name;
  }
  std::cout << MorphologyName(GetParam()) << ": largest excursion beyond a stop " << worst / kDegree << " degrees, "
            << worst_joint << "\n";
}

TEST_P(RobotWorldTest, JointAndBodyCounts) {
  const RobotModel& m = model();
  const bool quadruped = GetParam() == Morphology::kQuadruped;
  EXPECT_EQ(m.joints.size(), quadruped ? 13u : 17u);
  EXPECT_EQ(static_cast<int>(m.joints.size()), MotorCount(GetParam()));
  // main body, two parts per leg, claw base, two arms, two tips.
  EXPECT_EQ(m.parts.size(), quadruped ? 14u : 18u);
  RobotWorld world(m, 0.0, TouchRule::kTargetOnly);
  EXPECT_EQ(world.body_count(), static_cast<int>(m.parts.size()) + 1);
}

TEST_P(RobotWorldTest, PartMassesSumToTable1) {
  const RobotModel& m = model();
  // Table 1: main body 1 kg, each upper and lower leg 1 kg, claw base and each claw arm and tip
  // 0.25 kg. Quadruped 1 + 8 + 0.25 + 1 = 10.25; the hexapod's two more legs add 4 kg: 14.25.
  const double expected = GetParam() == Morphology::kQuadruped ? 10.25 : 14.25;
  double model_sum = 0;
  for (const PartSpec& part : m.parts) model_sum += part.mass;
  EXPECT_NEAR(model_sum, expected, 1e-12);
  // The ODE bodies carry those masses too.
  RobotWorld world(m, 0.0, TouchRule::kTargetOnly);
  double ode_sum = 0;
  for (int b = 0; b + 1 < world.body_count(); ++b) {
    dMass mass;
    dBodyGetMass(world.body(b), &mass);
    EXPECT_NEAR(mass.mass, m.parts[b].mass, 1e-12) << m.parts[b].name;
    ode_sum += mass.mass;
  }
  EXPECT_NEAR(ode_sum, expected, 1e-9);
  dMass target;
  dBodyGetMass(world.body(world.body_count() - 1), &target);
  EXPECT_NEAR(target.mass, 1.0, 1e-12);
}

TEST_P(RobotWorldTest, FreshWorldHasNoExplosionAndIsStill) {
  RobotWorld world(model(), 0.0, TouchRule::kTargetOnly);
  EXPECT_FALSE(world.Explosion().has_value()) << *world.Explosion();
  EXPECT_TRUE(world.IsStill());
}

TEST_P(RobotWorldTest, MovingBodyIsNotStill) {
  RobotWorld world(model(), 0.0, TouchRule::kTargetOnly);
  dBodySetLinearVel(world.body(0), 0.5, 0, 0);
  EXPECT_FALSE(world.IsStill());
  dBodySetLinearVel(world.body(0), 0, 0, 0);
  dBodySetAngularVel(world.body(world.body_count() - 1), 0, 0, 1.0);
  EXPECT_FALSE(world.IsStill());
}

TEST_P(RobotWorldTest, ExplosionNamesAFastPart) {
  const RobotModel& m = model();
  for (int b : {m.main_body, m.left_tip, 2}) {
    RobotWorld world(m, 0.0, TouchRule::kTargetOnly);
    dBodySetLinearVel(world.body(b), 1000, 0, 0);
    const auto reason = world.Explosion();
    ASSERT_TRUE(reason.has_value()) << m.parts[b].name;
    EXPECT_NE(reason->find(m.parts[b].name), std::string::npos) << *reason;
    EXPECT_NE(reason->find("speed"), std::string::npos) << *reason;
  }
  RobotWorld world(m, 0.0, TouchRule::kTargetOnly);
  dBodySetLinearVel(world.body(world.body_count() - 1), 0, 1000, 0);
  const auto reason = world.Explosion();
  ASSERT_TRUE(reason.has_value());
  EXPECT_NE(reason->find("target"), std::string::npos) << *reason;
  EXPECT_NE(reason->find("speed"), std::string::npos) << *reason;
}

TEST_P(RobotWorldTest, ExplosionNamesAFastSpinningPart) {
  const RobotModel& m = model();
  RobotWorld world(m, 0.0, TouchRule::kTargetOnly);
  dBodySetAngularVel(world.body(m.claw_base), 0, 5000, 0);
  const auto reason = world.Explosion();
  ASSERT_TRUE(reason.has_value());
  EXPECT_NE(reason->find("claw_base"), std::string::npos) << *reason;
  EXPECT_NE(reason->find("speed"), std::string::npos) << *reason;
}

TEST_P(RobotWorldTest, ExplosionReportsNonFiniteState) {
  const RobotModel& m = model();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  RobotWorld world(m, 0.0, TouchRule::kTargetOnly);
  dBodySetPosition(world.body(m.right_tip), nan, 0, 1);
  const auto reason = world.Explosion();
  ASSERT_TRUE(reason.has_value());
  EXPECT_NE(reason->find("not finite"), std::string::npos) << *reason;
  EXPECT_NE(reason->find(m.parts[m.right_tip].name), std::string::npos) << *reason;
}

TEST_P(RobotWorldTest, ExplosionNamesATornJoint) {
  const RobotModel& m = model();
  for (int j = 0; j < static_cast<int>(m.joints.size()); ++j) {
    if (m.joints[j].kind != JointKind::kKnee) continue;
    const int lower = m.joints[j].child;
    RobotWorld world(m, 0.0, TouchRule::kTargetOnly);
    const dReal* p = dBodyGetPosition(world.body(lower));
    dBodySetPosition(world.body(lower), p[0] + 1.0, p[1], p[2]);
    const auto reason = world.Explosion();
    ASSERT_TRUE(reason.has_value()) << m.joints[j].name;
    EXPECT_NE(reason->find(m.joints[j].name), std::string::npos) << *reason;
    EXPECT_NE(reason->find("torn"), std::string::npos) << *reason;
  }
}

TEST_P(RobotWorldTest, ExplosionNamesAPartFarFromTheBody) {
  const RobotModel& m = model();
  RobotWorld world(m, 0.0, TouchRule::kTargetOnly);
  const dReal* p = dBodyGetPosition(world.body(m.left_tip));
  dBodySetPosition(world.body(m.left_tip), p[0] + 20.0, p[1], p[2]);
  const auto reason = world.Explosion();
  ASSERT_TRUE(reason.has_value());
  EXPECT_NE(reason->find(m.parts[m.left_tip].name), std::string::npos) << *reason;
  EXPECT_NE(reason->find("from the main body"), std::string::npos) << *reason;
}

std::string MorphologyParamName(const ::testing::TestParamInfo<Morphology>& info) {
  return std::string(MorphologyName(info.param));
}
INSTANTIATE_TEST_SUITE_P(BothMorphologies, JointSigns, ::testing::Values(Morphology::kQuadruped, Morphology::kHexapod),
                         MorphologyParamName);
INSTANTIATE_TEST_SUITE_P(BothMorphologies, RobotWorldTest,
                         ::testing::Values(Morphology::kQuadruped, Morphology::kHexapod),
                         [](const ::testing::TestParamInfo<Morphology>& info) {
                           return std::string(MorphologyName(info.param));
                         });

}  // namespace
}  // namespace chainlab
