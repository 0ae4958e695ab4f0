// The robot and its world, as numbers: every dimension, mass, joint anchor, axis and limit of the
// paper's Table 1, the servo and contact constants, the sensor placement and the target's reference
// point. One RobotModel per morphology, built once (RobotModelFor) and never changed; a per-
// evaluation world (robot_world.h) is built from it. docs/model.md explains every number.
//
// Frames: world x forward (the robot faces +x), y to the robot's left, z up. The main body's centre
// starts at (0, 0, body_height). Angles are in radians inside the code; the table below gives
// degrees where the paper does.
#pragma once

#include <array>
#include <string>
#include <vector>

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
};

// Constants of the world and of the motors that both morphologies share.
namespace world_constants {
inline constexpr double kTimeStep = 0.005;           // s, the paper's step size
inline constexpr double kGravity = 9.81;             // m/s^2, down
inline constexpr double kServoGain = 5.0;            // dParamVel = gain * (desired - current), 1/s
inline constexpr double kTargetMargin = 0.95;        // desired angle = 0.95 (lo + o (hi - lo))
inline constexpr double kStrongMaxForce = 200.0;     // N m: legs and claw base
inline constexpr double kClawMaxForce = 50.0;        // N m: claw arms and tips
inline constexpr double kJointFudgeFactor = 0.1;     // dParamFudgeFactor, see docs/model.md
inline constexpr double kGroundFriction = 1.0;       // Coulomb mu, robot and target on the ground
inline constexpr double kClawFriction = 1.0;         // mu, claw parts on the target
inline constexpr double kClawRollingFriction = 1.0;  // rho of dContactRolling, claw parts on target
inline constexpr double kOtherFriction = 0.5;        // mu, any other pair (target on the robot)
inline constexpr int kMaxContactsPerPair = 4;
inline constexpr double kDistanceSensorRange = 5.0;  // m: D = max(0, 1 - r / range)
}  // namespace world_constants

// The model of a morphology. The returned reference lives for the whole process.
const RobotModel& RobotModelFor(Morphology morphology);

}  // namespace chainlab
