// From motor-neuron outputs to desired joint angles (worker/motors.h): which neuron drives each
// joint in each layout, and the 0.95 (lo + o (hi - lo)) mapping.
#include "worker/motors.h"

#include <gtest/gtest.h>

#include <numbers>
#include <tuple>
#include <vector>

#include "worker/robot_model.h"

namespace chainlab {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

std::vector<int> NeuronsOfJoints(const MotorMap& map) {
  std::vector<int> out;
  for (int j = 0; j < map.joints(); ++j) out.push_back(map.NeuronOf(j));
  return out;
}

TEST(MotorMap, QuadrupedStandardArmsShareNeuron9TipsNeuron10) {
  const MotorMap map(RobotModelFor(Morphology::kQuadruped), NeuronLayout::kStandard);
  EXPECT_EQ(map.neurons(), 11);
  EXPECT_EQ(map.joints(), 13);
  EXPECT_EQ(NeuronsOfJoints(map), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 10, 10}));
}

TEST(MotorMap, HexapodStandardArmsShareNeuron13TipsNeuron14) {
  const MotorMap map(RobotModelFor(Morphology::kHexapod), NeuronLayout::kStandard);
  EXPECT_EQ(map.neurons(), 15);
  EXPECT_EQ(map.joints(), 17);
  EXPECT_EQ(NeuronsOfJoints(map), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 13, 14, 14}));
}

TEST(MotorMap, QuadrupedCompactArmsAndTipsShareNeuron9) {
  const MotorMap map(RobotModelFor(Morphology::kQuadruped), NeuronLayout::kCompact);
  EXPECT_EQ(map.neurons(), 10);
  EXPECT_EQ(NeuronsOfJoints(map), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 9}));
}

TEST(MotorMap, HexapodCompactArmsAndTipsShareNeuron13) {
  const MotorMap map(RobotModelFor(Morphology::kHexapod), NeuronLayout::kCompact);
  EXPECT_EQ(map.neurons(), 14);
  EXPECT_EQ(NeuronsOfJoints(map), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 13, 13, 13}));
}

TEST(MotorMap, NeuronsMatchTheJointKinds) {
  // The claw joints sit after the legs in motor order: base, left arm, right arm, left tip, right tip.
  for (Morphology m : {Morphology::kQuadruped, Morphology::kHexapod}) {
    const RobotModel& model = RobotModelFor(m);
    const int legs = LegCount(m) * 2;
    EXPECT_EQ(model.joints[legs].kind, JointKind::kClawBase);
    EXPECT_EQ(model.joints[legs + 1].kind, JointKind::kClawArm);
    EXPECT_EQ(model.joints[legs + 2].kind, JointKind::kClawArm);
    EXPECT_EQ(model.joints[legs + 3].kind, JointKind::kClawTip);
    EXPECT_EQ(model.joints[legs + 4].kind, JointKind::kClawTip);
    EXPECT_EQ(model.claw_base_joint, legs);
  }
}

// Table 1's ranges, in degrees, by joint kind.
struct Range {
  double lo, hi;
};
Range Table1Range(JointKind kind) {
  switch (kind) {
    case JointKind::kHip:
    case JointKind::kKnee: return {-20, 20};
    case JointKind::kClawBase: return {-1, 120};
    case JointKind::kClawArm: return {-45, 0};
    case JointKind::kClawTip: return {-75, 0};
  }
  return {0, 0};
}

class DesiredAngles : public ::testing::TestWithParam<std::tuple<Morphology, NeuronLayout, double>> {};

TEST_P(DesiredAngles, AreNinetyFivePercentOfTheRangePoint) {
  const auto [morphology, layout, o] = GetParam();
  const RobotModel& model = RobotModelFor(morphology);
  const MotorMap map(model, layout);
  const std::vector<double> outputs(map.neurons(), o);
  std::vector<double> desired(map.joints(), -99.0);
  map.DesiredAngles(outputs, desired);
  for (int j = 0; j < map.joints(); ++j) {
    const JointSpec& joint = model.joints[j];
    const Range r = Table1Range(joint.kind);
    EXPECT_NEAR(joint.lo, r.lo * kDegree, 1e-12) << joint.name;
    EXPECT_NEAR(joint.hi, r.hi * kDegree, 1e-12) << joint.name;
    EXPECT_NEAR(desired[j], 0.95 * (r.lo + o * (r.hi - r.lo)) * kDegree, 1e-12) << joint.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Outputs, DesiredAngles,
                         ::testing::Combine(::testing::Values(Morphology::kQuadruped, Morphology::kHexapod),
                                            ::testing::Values(NeuronLayout::kStandard, NeuronLayout::kCompact),
                                            ::testing::Values(0.0, 0.5, 1.0)));

TEST(DesiredAngles, EachJointReadsItsOwnNeuron) {
  const RobotModel& model = RobotModelFor(Morphology::kQuadruped);
  const MotorMap map(model, NeuronLayout::kStandard);
  std::vector<double> outputs(map.neurons());
  for (int i = 0; i < map.neurons(); ++i) outputs[i] = (i + 1) / 12.0;  // all different
  std::vector<double> desired(map.joints());
  map.DesiredAngles(outputs, desired);
  // Joint 3 (knee_front_right) listens to neuron 3; both tips to neuron 10.
  const JointSpec& knee = model.joints[3];
  EXPECT_NEAR(desired[3], 0.95 * (knee.lo + (4 / 12.0) * (knee.hi - knee.lo)), 1e-12);
  const JointSpec& tip = model.joints[12];
  EXPECT_NEAR(desired[12], 0.95 * (tip.lo + (11 / 12.0) * (tip.hi - tip.lo)), 1e-12);
  EXPECT_DOUBLE_EQ(desired[11], desired[12]);  // left and right tip
  EXPECT_DOUBLE_EQ(desired[9], desired[10]);   // left and right arm
  const JointSpec& arm = model.joints[9];
  EXPECT_NEAR(desired[9], 0.95 * (arm.lo + (10 / 12.0) * (arm.hi - arm.lo)), 1e-12);
  const JointSpec& base = model.joints[8];
  EXPECT_NEAR(desired[8], 0.95 * (base.lo + (9 / 12.0) * (base.hi - base.lo)), 1e-12);
}

TEST(DesiredAngles, HoldAtZeroOutputs) {
  // The outputs that hold each joint at angle 0: 0.5 for the legs, 1/121 for the claw base, 1 for
  // the arms and tips (their hi stop is 0).
  const RobotModel& model = RobotModelFor(Morphology::kHexapod);
  const MotorMap map(model, NeuronLayout::kStandard);
  std::vector<double> outputs(map.neurons(), 0.5);
  outputs[12] = 1.0 / 121.0;
  outputs[13] = outputs[14] = 1.0;
  std::vector<double> desired(map.joints(), -99.0);
  map.DesiredAngles(outputs, desired);
  for (int j = 0; j < map.joints(); ++j) EXPECT_NEAR(desired[j], 0.0, 1e-12) << model.joints[j].name;
}

}  // namespace
}  // namespace chainlab
