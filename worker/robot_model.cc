#include "worker/robot_model.h"

#include <cmath>
#include <numbers>

namespace chainlab {
namespace {

constexpr double Degrees(double degrees) { return degrees * std::numbers::pi / 180.0; }

// ---- The paper's Table 1 -------------------------------------------------------------------
namespace table1 {
constexpr Vec3 kTargetSize{0.4, 0.4, 1.4};
constexpr double kTargetMass = 1.0;
constexpr Vec3 kMainBodySize{3.0, 1.0, 0.3};
constexpr double kMainBodyMass = 1.0;
constexpr double kLegLength = 0.7, kLegRadius = 0.1, kLegMass = 1.0;  // upper and lower leg
constexpr double kClawBaseRadius = 0.1, kClawBaseMass = 0.25;
constexpr double kClawPartLength = 0.8, kClawPartRadius = 0.1, kClawPartMass = 0.25;  // arm, tip
constexpr double kHipLo = Degrees(-20), kHipHi = Degrees(20);
constexpr double kKneeLo = Degrees(-20), kKneeHi = Degrees(20);
constexpr double kClawBaseLo = Degrees(-1), kClawBaseHi = Degrees(120);
constexpr double kClawArmLo = Degrees(-45), kClawArmHi = Degrees(0);
constexpr double kClawTipLo = Degrees(-75), kClawTipHi = Degrees(0);
}  // namespace table1

// ---- Our placement of the parts (the paper gives none; docs/model.md says why) -------------
namespace layout {
// Hips on the body's long sides at mid-height, the leg axis one leg radius outside the side.
constexpr double kHipX = table1::kMainBodySize.x / 2 - table1::kLegRadius;  // 1.4: front/back
constexpr double kHipY = table1::kMainBodySize.y / 2 + table1::kLegRadius;  // 0.6
// Standing on straight legs: hip to foot 2 * 0.7, plus the foot capsule's end cap.
constexpr double kBodyHeight = 2 * table1::kLegLength + table1::kLegRadius;  // 1.5
// The claw base's centre (ModelParameters claw_base_x, claw_base_z: by default just ahead of and
// below the front edge of the main body). Both claw arms hinge at the claw base's centre; at rest
// each points forward and outward by the arm opening (ModelParameters arm_open_degrees); each tip
// hinges at its arm's end and points forward and outward by kTipOpenAngle. The back sensor: on the
// top face, on the centre line, ModelParameters back_sensor_x ahead of the body's centre.
constexpr double kTipOpenAngle = Degrees(0);
// d = 0: the target's centre this far ahead of the claw base's centre, between the open tips.
constexpr double kTargetAheadOfClawBase = 0.9;
}  // namespace layout

Vec3 Add(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 Scale(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }

struct Builder {
  RobotModel model;

  int AddPart(PartSpec part) {
    model.parts.push_back(std::move(part));
    return static_cast<int>(model.parts.size()) - 1;
  }
  int AddCapsule(std::string name, PartKind kind, Vec3 start, Vec3 direction, double length, double radius,
                 double mass) {
    return AddPart(
        {std::move(name), kind, Add(start, Scale(direction, length / 2)), direction, {}, radius, length, mass});
  }
  void AddJoint(std::string name, JointKind kind, int parent, int child, Vec3 anchor, Vec3 axis, double lo, double hi,
                double max_force) {
    model.joints.push_back({std::move(name), kind, parent, child, anchor, axis, lo, hi, max_force});
  }
};

}  // namespace

RobotModel BuildRobotModel(Morphology morphology, const ModelParameters& params) {
  using namespace table1;
  using namespace layout;
  const double kStrongMaxForce = params.strong_max_force;
  const double kClawMaxForce = params.claw_max_force;
  const Vec3 kClawBaseLocal{params.claw_base_x, 0.0, params.claw_base_z};
  const double kArmOpenAngle = Degrees(params.arm_open_degrees);
  Builder b;
  b.model.morphology = morphology;
  b.model.params = params;

  const Vec3 body_centre{0, 0, kBodyHeight};
  b.model.main_body =
      b.AddPart({"main_body", PartKind::kMainBody, body_centre, {}, kMainBodySize, 0, 0, kMainBodyMass});

  // Legs, front to back, left before right. Sagittal hinges: axis -y, so that a positive angle
  // swings the foot forward.
  std::vector<std::pair<std::string, double>> rows = {{"front", kHipX}};
  if (morphology == Morphology::kHexapod) rows.push_back({"middle", 0.0});
  rows.push_back({"back", -kHipX});
  const Vec3 down{0, 0, -1};
  const Vec3 sagittal_axis{0, -1, 0};
  for (const auto& [row, x] : rows) {
    for (const auto& [side, y] : {std::pair<std::string, double>{"left", kHipY}, {"right", -kHipY}}) {
      const std::string leg = row + "_" + side;
      const Vec3 hip{x, y, kBodyHeight};
      const Vec3 knee = Add(hip, Scale(down, kLegLength));
      const int upper =
          b.AddCapsule("upper_leg_" + leg, PartKind::kUpperLeg, hip, down, kLegLength, kLegRadius, kLegMass);
      const int lower =
          b.AddCapsule("lower_leg_" + leg, PartKind::kLowerLeg, knee, down, kLegLength, kLegRadius, kLegMass);
      b.AddJoint("hip_" + leg, JointKind::kHip, b.model.main_body, upper, hip, sagittal_axis, kHipLo, kHipHi,
                 kStrongMaxForce);
      b.AddJoint("knee_" + leg, JointKind::kKnee, upper, lower, knee, sagittal_axis, kKneeLo, kKneeHi, kStrongMaxForce);
    }
  }

  // The claw. The base tips the claw up and back (axis -y: positive lifts). Arms and tips swing in
  // the plane parallel to the ground; the left pincer's axis is +z and the right's -z, so that a
  // negative angle closes either pincer toward the centre line.
  const Vec3 base = Add(body_centre, kClawBaseLocal);
  b.model.claw_base = b.AddPart({"claw_base", PartKind::kClawBase, base, {}, {}, kClawBaseRadius, 0, kClawBaseMass});
  b.model.claw_base_joint = static_cast<int>(b.model.joints.size());
  b.AddJoint("claw_base", JointKind::kClawBase, b.model.main_body, b.model.claw_base, base, sagittal_axis, kClawBaseLo,
             kClawBaseHi, kStrongMaxForce);
  int arms[2], tips[2];
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;  // left, right
    const std::string name = side == 0 ? "left" : "right";
    const Vec3 arm_direction{std::cos(kArmOpenAngle), sign * std::sin(kArmOpenAngle), 0};
    const Vec3 tip_direction{std::cos(kTipOpenAngle), sign * std::sin(kTipOpenAngle), 0};
    const Vec3 arm_end = Add(base, Scale(arm_direction, kClawPartLength));
    arms[side] = b.AddCapsule("claw_arm_" + name, PartKind::kClawArm, base, arm_direction, kClawPartLength,
                              kClawPartRadius, kClawPartMass);
    tips[side] = b.AddCapsule("claw_tip_" + name, PartKind::kClawTip, arm_end, tip_direction, kClawPartLength,
                              kClawPartRadius, kClawPartMass);
  }
  const Vec3 up{0, 0, 1}, down_axis{0, 0, -1};
  b.AddJoint("claw_arm_left", JointKind::kClawArm, b.model.claw_base, arms[0], base, up, kClawArmLo, kClawArmHi,
             kClawMaxForce);
  b.AddJoint("claw_arm_right", JointKind::kClawArm, b.model.claw_base, arms[1], base, down_axis, kClawArmLo, kClawArmHi,
             kClawMaxForce);
  for (int side = 0; side < 2; ++side) {
    const PartSpec& arm = b.model.parts[arms[side]];
    const Vec3 arm_end = Add(arm.centre, Scale(arm.axis, arm.length / 2));
    b.AddJoint(side == 0 ? "claw_tip_left" : "claw_tip_right", JointKind::kClawTip, arms[side], tips[side], arm_end,
               side == 0 ? up : down_axis, kClawTipLo, kClawTipHi, kClawMaxForce);
  }
  b.model.left_arm = arms[0];
  b.model.right_arm = arms[1];
  b.model.left_tip = tips[0];
  b.model.right_tip = tips[1];

  b.model.back_sensor_local = {params.back_sensor_x, 0, kMainBodySize.z / 2};
  b.model.target_size = kTargetSize;
  b.model.target_mass = kTargetMass;
  b.model.target_x_at_zero = base.x + kTargetAheadOfClawBase;
  return b.model;
}

const RobotModel& RobotModelFor(Morphology morphology) {
  static const RobotModel quadruped = BuildRobotModel(Morphology::kQuadruped, {});
  static const RobotModel hexapod = BuildRobotModel(Morphology::kHexapod, {});
  return morphology == Morphology::kQuadruped ? quadruped : hexapod;
}

const RobotModel& RobotModels::For(Morphology morphology, const ModelParameters& params) {
  if (params == ModelParameters{}) return RobotModelFor(morphology);
  for (const auto& model : built_) {
    if (model->morphology == morphology && model->params == params) return *model;
  }
  built_.push_back(std::make_unique<RobotModel>(BuildRobotModel(morphology, params)));
  return *built_.back();
}

}  // namespace chainlab
