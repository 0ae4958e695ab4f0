#include "worker/robot_world.h"

#include <cmath>
#include <cstdint>

namespace chainlab {
namespace {

// Collision classes (ODE category and collide bits).
constexpr unsigned long kGroundBit = 1, kTargetBit = 2, kRobotBit = 4;

// Geom user data: the index into the world's bodies_, or kGroundData for the plane.
constexpr std::intptr_t kGroundData = -1;

void* IndexData(int index) { return reinterpret_cast<void*>(static_cast<std::intptr_t>(index)); }
int DataIndex(dGeomID geom) { return static_cast<int>(reinterpret_cast<std::intptr_t>(dGeomGetData(geom))); }

double Norm(const dReal* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
bool Finite3(const dReal* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

}  // namespace

void NearCallback(void* data, dGeomID a, dGeomID b) { static_cast<RobotWorld*>(data)->OnPair(a, b); }

RobotWorld::RobotWorld(const RobotModel& model, double target_distance, TouchRule touch_rule)
    : model_(model), touch_rule_(touch_rule), on_ground_(model.parts.size(), 0) {
  using namespace world_constants;
  world_ = dWorldCreate();
  // A threading implementation of the world's own: ODE's default one is shared by every world of
  // the process and unsafe when worlds step on several threads at once.
  threading_ = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_), threading_);
  dWorldSetGravity(world_, 0, 0, -kGravity);
  space_ = dSimpleSpaceCreate(nullptr);
  contacts_ = dJointGroupCreate(0);

  ground_ = dCreatePlane(space_, 0, 0, 1, 0);
  dGeomSetData(ground_, reinterpret_cast<void*>(kGroundData));
  dGeomSetCategoryBits(ground_, kGroundBit);
  dGeomSetCollideBits(ground_, kTargetBit | kRobotBit);

  // Robot parts.
  for (const PartSpec& part : model.parts) {
    dBodyID body = dBodyCreate(world_);
    dMass mass;
    dGeomID geom = nullptr;
    switch (part.kind) {
      case PartKind::kMainBody:
        dMassSetBoxTotal(&mass, part.mass, part.box_size.x, part.box_size.y, part.box_size.z);
        geom = dCreateBox(space_, part.box_size.x, part.box_size.y, part.box_size.z);
        break;
      case PartKind::kClawBase:
        dMassSetSphereTotal(&mass, part.mass, part.radius);
        geom = dCreateSphere(space_, part.radius);
        break;
      default: {
        dMassSetCapsuleTotal(&mass, part.mass, 3, part.radius, part.length);
        geom = dCreateCapsule(space_, part.radius, part.length);
        dMatrix3 rotation;
        dRFromZAxis(rotation, part.axis.x, part.axis.y, part.axis.z);
        dBodySetRotation(body, rotation);
      }
    }
    dBodySetMass(body, &mass);
    dBodySetPosition(body, part.centre.x, part.centre.y, part.centre.z);
    dGeomSetBody(geom, body);
    dGeomSetData(geom, IndexData(static_cast<int>(bodies_.size())));
    dGeomSetCategoryBits(geom, kRobotBit);
    dGeomSetCollideBits(geom, kGroundBit | kTargetBit);
    bodies_.push_back(body);
    geoms_.push_back(geom);
  }

  // The target, standing upright on the ground.
  {
    dBodyID body = dBodyCreate(world_);
    dMass mass;
    const Vec3& s = model.target_size;
    dMassSetBoxTotal(&mass, model.target_mass, s.x, s.y, s.z);
    dBodySetMass(body, &mass);
    dBodySetPosition(body, model.target_x_at_zero + target_distance, 0, s.z / 2);
    dGeomID geom = dCreateBox(space_, s.x, s.y, s.z);
    dGeomSetBody(geom, body);
    dGeomSetData(geom, IndexData(static_cast<int>(bodies_.size())));
    dGeomSetCategoryBits(geom, kTargetBit);
    dGeomSetCollideBits(geom, kGroundBit | kRobotBit);
    target_ = static_cast<int>(bodies_.size());
    bodies_.push_back(body);
    geoms_.push_back(geom);
  }

  // Hinges with their stops and servo strengths; the servo speed is set every step.
  for (const JointSpec& spec : model.joints) {
    dJointID joint = dJointCreateHinge(world_, nullptr);
    dJointAttach(joint, bodies_[spec.parent], bodies_[spec.child]);
    dJointSetHingeAnchor(joint, spec.anchor.x, spec.anchor.y, spec.anchor.z);
    // ODE's hinge angle grows as body 2 turns about the negated axis (checked by the test
    // JointSigns*), so it gets -axis: a positive angle then turns the child about spec.axis.
    dJointSetHingeAxis(joint, -spec.axis.x, -spec.axis.y, -spec.axis.z);
    dJointSetHingeParam(joint, dParamLoStop, spec.lo);
    dJointSetHingeParam(joint, dParamHiStop, spec.hi);
    dJointSetHingeParam(joint, dParamFMax, spec.max_force);
    dJointSetHingeParam(joint, dParamFudgeFactor, kJointFudgeFactor);
    dJointSetHingeParam(joint, dParamVel, 0);
    joints_.push_back(joint);
  }
}

RobotWorld::~RobotWorld() {
  dJointGroupDestroy(contacts_);
  dSpaceDestroy(space_);  // destroys its geoms
  dWorldDestroy(world_);  // destroys its bodies and joints
  if (!broken_) dThreadingFreeImplementation(threading_);
}

SensorValues RobotWorld::ReadSensors() const {
  const dReal* target = dBodyGetPosition(bodies_[target_]);
  auto distance_to_target = [target](const dReal* p) {
    const double dx = p[0] - target[0], dy = p[1] - target[1], dz = p[2] - target[2];
    return DistanceSensor(std::sqrt(dx * dx + dy * dy + dz * dz));
  };
  dVector3 back;
  const Vec3& local = model_.back_sensor_local;
  dBodyGetRelPointPos(bodies_[model_.main_body], local.x, local.y, local.z, back);
  const JointSpec& claw_base = model_.joints[model_.claw_base_joint];
  const double rotation = (JointAngle(model_.claw_base_joint) - claw_base.lo) / (claw_base.hi - claw_base.lo);
  SensorValues s;
  s[kTouchLeft] = touch_left_ ? 1.0 : 0.0;
  s[kTouchRight] = touch_right_ ? 1.0 : 0.0;
  s[kDistanceLeft] = distance_to_target(dBodyGetPosition(bodies_[model_.left_tip]));
  s[kDistanceRight] = distance_to_target(dBodyGetPosition(bodies_[model_.right_tip]));
  s[kClawRotation] = rotation;
  s[kDistanceBack] = distance_to_target(back);
  return s;
}

void RobotWorld::DriveMotors(std::span<const double> desired_angles) {
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const double error = desired_angles[j] - dJointGetHingeAngle(joints_[j]);
    dJointSetHingeParam(joints_[j], dParamVel, model_.params.servo_gain * error);
  }
}

void RobotWorld::Collide() {
  touch_left_ = touch_right_ = false;
  on_ground_.assign(model_.parts.size(), 0);
  dSpaceCollide(space_, this, NearCallback);
}

void RobotWorld::Advance() {
  dWorldStep(world_, world_constants::kTimeStep);
  dJointGroupEmpty(contacts_);
}

void RobotWorld::Step() {
  Collide();
  Advance();
}

void RobotWorld::OnPair(dGeomID a, dGeomID b) {
  using namespace world_constants;
  dContactGeom contact_geoms[kMaxContactsPerPair];
  const int count = dCollide(a, b, kMaxContactsPerPair, contact_geoms, sizeof(dContactGeom));
  if (count == 0) return;

  const int ia = DataIndex(a), ib = DataIndex(b);
  const bool ground = ia == kGroundData || ib == kGroundData;
  const bool with_target = ia == target_ || ib == target_;
  const int robot_part = ia != target_ && ia != kGroundData ? ia : (ib != target_ && ib != kGroundData ? ib : -1);
  const bool claw_part = robot_part >= 0 && (model_.parts[robot_part].kind == PartKind::kClawArm ||
                                             model_.parts[robot_part].kind == PartKind::kClawTip);

  // Touch sensors: a claw tip in contact with the target (or, by the other ruling, anything).
  if (robot_part == model_.left_tip && (with_target || touch_rule_ == TouchRule::kAnyObject)) touch_left_ = true;
  if (robot_part == model_.right_tip && (with_target || touch_rule_ == TouchRule::kAnyObject)) touch_right_ = true;
  if (ground && robot_part >= 0) on_ground_[static_cast<std::size_t>(robot_part)] = 1;

  dContact contact{};
  contact.surface.mode = dContactApprox1;
  if (ground) {
    contact.surface.mu = model_.params.ground_friction;
  } else if (with_target && claw_part) {
    contact.surface.mode |= dContactRolling;
    contact.surface.mu = model_.params.claw_friction;
    contact.surface.rho = contact.surface.rho2 = contact.surface.rhoN = model_.params.claw_rolling_friction;
  } else {
    contact.surface.mu = kOtherFriction;
  }
  dBodyID body_a = dGeomGetBody(a), body_b = dGeomGetBody(b);
  for (int i = 0; i < count; ++i) {
    contact.geom = contact_geoms[i];
    dJointID joint = dJointCreateContact(world_, contacts_, &contact);
    dJointAttach(joint, body_a, body_b);
  }
}

std::optional<std::string> RobotWorld::Explosion() const {
  using namespace world_limits;
  const dReal* main = dBodyGetPosition(bodies_[model_.main_body]);
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const std::string name = static_cast<int>(i) == target_ ? "target" : model_.parts[i].name;
    const dReal* p = dBodyGetPosition(bodies_[i]);
    const dReal* v = dBodyGetLinearVel(bodies_[i]);
    const dReal* w = dBodyGetAngularVel(bodies_[i]);
    if (!Finite3(p) || !Finite3(v) || !Finite3(w)) return name + ": state is not finite";
    if (Norm(v) > kMaxLinearSpeed) return name + ": linear speed " + std::to_string(Norm(v)) + " m/s";
    if (Norm(w) > kMaxAngularSpeed) return name + ": angular speed " + std::to_string(Norm(w)) + " rad/s";
    if (Norm(p) > kMaxTravel) return name + ": " + std::to_string(Norm(p)) + " m from the origin";
    if (static_cast<int>(i) != target_) {
      const dReal d[3] = {p[0] - main[0], p[1] - main[1], p[2] - main[2]};
      if (Norm(d) > kMaxPartSpread) return name + ": " + std::to_string(Norm(d)) + " m from the main body";
    }
  }
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    dVector3 a1, a2;
    dJointGetHingeAnchor(joints_[j], a1);
    dJointGetHingeAnchor2(joints_[j], a2);
    const dReal gap[3] = {a1[0] - a2[0], a1[1] - a2[1], a1[2] - a2[2]};
    if (!Finite3(gap) || Norm(gap) > kMaxJointGap) {
      return model_.joints[j].name + ": joint torn apart (anchors " + std::to_string(Norm(gap)) + " m apart)";
    }
  }
  return std::nullopt;
}

bool RobotWorld::IsStill() const {
  for (dBodyID body : bodies_) {
    if (Norm(dBodyGetLinearVel(body)) >= model_.params.still_linear_speed) return false;
    if (Norm(dBodyGetAngularVel(body)) >= model_.params.still_angular_speed) return false;
  }
  return true;
}

BodyPose RobotWorld::Pose(int body) const {
  BodyPose pose;
  const dReal* p = dBodyGetPosition(bodies_[body]);
  const dReal* q = dBodyGetQuaternion(bodies_[body]);
  for (int i = 0; i < 3; ++i) pose.position[i] = p[i];
  for (int i = 0; i < 4; ++i) pose.quaternion[i] = q[i];
  return pose;
}

}  // namespace chainlab
