// One evaluation's ODE world: ground plane, target box and robot, built from a RobotModel and torn
// down with this object. Owns every ODE handle it creates. Not copyable; one thread at a time.
//
// Contacts: only robot-ground, robot-target and target-ground pairs collide (the robot's parts
// never collide with each other; see docs/model.md). Claw-arm and claw-tip contacts with the target
// use rolling friction, without which a box held by one contact per tip pivots and slips.
#pragma once

#include <ode/ode.h>

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/evaluation.h"
#include "worker/robot_model.h"
#include "worker/sensors.h"

namespace chainlab {

struct BodyPose {
  double position[3];
  double quaternion[4];  // w, x, y, z
};

class RobotWorld {
 public:
  // Builds the world with the target at target_distance (m, >= 0 by the caller's check).
  // REQUIRES: InitOde() succeeded.
  RobotWorld(const RobotModel& model, double target_distance, TouchRule touch_rule);
  ~RobotWorld();
  RobotWorld(const RobotWorld&) = delete;
  RobotWorld& operator=(const RobotWorld&) = delete;

  // The six sensors as they are now; touch reflects the contacts of the last Step().
  SensorValues ReadSensors() const;
  // Whether robot part `part` (model order) touched the ground in the last Step() (for the gait
  // figure: a lower leg's ground contact is its foot's).
  bool OnGround(int part) const { return on_ground_[static_cast<std::size_t>(part)] != 0; }
  // Sets each joint's servo toward its desired angle (radians, one per joint in motor order):
  // dParamVel = gain * (desired - current), capped by the joint's dParamFMax.
  void DriveMotors(std::span<const double> desired_angles);
  // Collides, steps the world by one time step with dWorldStep, and clears the contacts.
  void Step();
  void Collide();  // the first half of Step(), exposed for profiling
  void Advance();  // the second half: dWorldStep and contact clean-up

  // Why the simulation has blown up, if it has: a NaN or infinite state, a body faster or further
  // than the bounds of docs/model.md, or a joint whose two anchors have come apart.
  std::optional<std::string> Explosion() const;
  // True if every body's linear and angular speed is below the still thresholds.
  bool IsStill() const;

  double JointAngle(int joint) const { return dJointGetHingeAngle(joints_[joint]); }
  int body_count() const { return static_cast<int>(bodies_.size()); }  // robot parts, then target
  BodyPose Pose(int body) const;
  // Marks the world as left inconsistent by an ODE fatal error (an OdeFatalError thrown out of a
  // step). Its threading implementation is then not freed (ODE would assert on its unfinished job
  // list and end the process): a small leak per such failure, instead of a crash.
  void MarkBroken() { broken_ = true; }

  // The ODE body of a robot part (model order) or of the target (index body_count() - 1), for
  // diagnostics and fault injection in tests. The world keeps ownership.
  dBodyID body(int index) const { return bodies_[index]; }
  // The main body's centre x, for the forward displacement.
  double MainBodyX() const { return dBodyGetPosition(bodies_[model_.main_body])[0]; }

 private:
  friend void NearCallback(void* data, dGeomID a, dGeomID b);
  void OnPair(dGeomID a, dGeomID b);

  const RobotModel& model_;
  TouchRule touch_rule_;
  dWorldID world_ = nullptr;
  dThreadingImplementationID threading_ = nullptr;
  dSpaceID space_ = nullptr;
  dJointGroupID contacts_ = nullptr;
  dGeomID ground_ = nullptr;
  std::vector<dBodyID> bodies_;   // parts in model order, then the target
  std::vector<dGeomID> geoms_;    // parallel to bodies_
  std::vector<dJointID> joints_;  // model joints in motor order
  int target_ = -1;               // index of the target in bodies_
  bool touch_left_ = false, touch_right_ = false;
  std::vector<char> on_ground_;  // per robot part, set by the last Collide()
  bool broken_ = false;
};

// Bounds and thresholds of the integrity and stillness checks (docs/model.md).
namespace world_limits {
inline constexpr double kMaxLinearSpeed = 100.0;                 // m/s: faster is an explosion
inline constexpr double kMaxAngularSpeed = 1000.0;               // rad/s
inline constexpr double kMaxPartSpread = 10.0;                   // m: a part this far from the main body has left
inline constexpr double kMaxTravel = 1000.0;                     // m from the origin, for any body
inline constexpr double kMaxJointGap = 0.25;                     // m between a hinge's two anchors
// (The stillness thresholds of the early stop are open choices: ModelParameters.)

}  // namespace world_limits

}  // namespace chainlab
