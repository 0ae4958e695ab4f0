// The robot and its world, as numbers: every dimension, mass, joint anchor, axis and limit of the
// paper's Table 1, the servo and contact constants, the sensor placement and the target's reference
// point. One RobotModel per morphology and set of open choices (common/model_parameters.h: a
// campaign variant's), built once and never changed; a per-evaluation world (robot_world.h) is built
// from it. docs/model.md explains every number.
//
// Frames: world x forward (the robot faces +x), y to the robot's left, z up. The main body's centre
// starts at (0, 0, body_height). Angles are in radians inside the code; the table below gives
// degrees where the paper does.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "common/model_parameters.h"
#include "common/morphology.h"

namespace chainlab {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

// The physical parts; the index of a part in RobotModel::parts.
enum class PartKind { kMainBody, kUpperLeg, kLowerLeg, kClawBase, kClawArm, kClawTip };

// One rigid body of the robot. Legs and claw parts are capsules whose cylindrical part has the
// paper's length, centred between the part's two joints; the main body is a box; the claw base a
// sphere.
struct PartSpec {
  std::string name;  // e.g. "upper_leg_front_left"; used in traces and docs
  PartKind kind;
  Vec3 centre;        // world position at rest
  Vec3 axis;          // capsule: unit direction of its long axis at rest; unused otherwise
  Vec3 box_size;      // box: full lengths along x, y, z; unused otherwise
  double radius = 0;  // capsule and sphere
  double length = 0;  // capsule: length of the cylindrical part
  double mass = 0;    // kg
};

// What drives a joint: which neuron, and which servo strength.
enum class JointKind { kHip, kKnee, kClawBase, kClawArm, kClawTip };

// One hinge, driven by one motor. Angle 0 is the rest pose in which the robot is built.
struct JointSpec {
  std::string name;
  JointKind kind;
  int parent;        // index into parts (ODE body 1)
  int child;         // index into parts (ODE body 2)
  Vec3 anchor;       // world position at rest
  Vec3 axis;         // world direction at rest; a positive angle turns the child about it
  double lo;         // joint stop, radians
  double hi;         // joint stop, radians
  double max_force;  // dParamFMax of the servo, N m
};

struct RobotModel {
  Morphology morphology;
  std::vector<PartSpec> parts;    // parts[0] is the main body
  std::vector<JointSpec> joints;  // in motor order: legs (hip, knee) front to back, left before
                                  // right; then claw base, left arm, right arm, left tip, right tip
  // Special parts, by index into parts.
  int main_body = 0;
  int claw_base = -1;
  int claw_base_joint = -1;  // index into joints
  int left_tip = -1, right_tip = -1;
  int left_arm = -1, right_arm = -1;

  // The distance sensor on the robot's back, in the main body's frame (on its top face).
  Vec3 back_sensor_local;

  // The target object: a box standing upright. At target distance d its centre is at
  // (target_x_at_zero + d, 0, target_size.z / 2).
  Vec3 target_size;
  double target_mass = 0;
  double target_x_at_zero = 0;

  // The open choices it was built with: its geometry above follows them, and the world reads its
  // frictions, servo gain and early-stop thresholds from them.
  ModelParameters params;
};

// Constants of the world and of the motors that both morphologies share (the servo gain, maximum
// forces and the claw's and ground's frictions are open choices: ModelParameters).
namespace world_constants {
inline constexpr double kTimeStep = 0.005;           // s, the paper's step size
inline constexpr double kGravity = 9.81;             // m/s^2, down
inline constexpr double kTargetMargin = 0.95;        // desired angle = 0.95 (lo + o (hi - lo))
inline constexpr double kJointFudgeFactor = 0.1;     // dParamFudgeFactor, see docs/model.md
inline constexpr double kOtherFriction = 0.5;        // mu, any other pair (target on the robot)
inline constexpr int kMaxContactsPerPair = 4;
inline constexpr double kDistanceSensorRange = 5.0;  // m: D = max(0, 1 - r / range)
}  // namespace world_constants

// The model of a morphology with the default open choices. The returned reference lives for the
// whole process.
const RobotModel& RobotModelFor(Morphology morphology);

// The model of a morphology with the open choices `params` (built anew: RobotModels caches them).
RobotModel BuildRobotModel(Morphology morphology, const ModelParameters& params);

// The models an evaluator has built, one per morphology and set of open choices, kept for as long as
// it lives (a campaign has a few variants). Not thread-safe: one per evaluating thread.
class RobotModels {
 public:
  // The model of `morphology` with `params`: RobotModelFor's for the defaults, else built once.
  const RobotModel& For(Morphology morphology, const ModelParameters& params);

 private:
  std::vector<std::unique_ptr<RobotModel>> built_;  // (stable addresses: worlds keep references)
};

}  // namespace chainlab
