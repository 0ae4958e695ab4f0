#include "worker/model_description.h"

#include <cstdio>
#include <numbers>

#include "common/fnv_hash.h"
#include "common/genome.h"
#include "worker/fitness.h"
#include "worker/robot_world.h"

namespace chainlab {
namespace {

nlohmann::json ToJson(Vec3 v) { return {v.x, v.y, v.z}; }
double Deg(double radians) { return radians * 180.0 / std::numbers::pi; }

std::string_view PartKindName(PartKind kind) {
  switch (kind) {
    case PartKind::kMainBody: return "box";
    case PartKind::kClawBase: return "sphere";
    default: return "capsule";
  }
}

}  // namespace

nlohmann::json DescribeModel(const RobotModel& model) {
  nlohmann::json parts = nlohmann::json::array();
  double total_mass = 0;
  for (const PartSpec& p : model.parts) {
    nlohmann::json part = {
        {"name", p.name}, {"shape", PartKindName(p.kind)}, {"centre", ToJson(p.centre)}, {"mass", p.mass}};
    if (p.kind == PartKind::kMainBody) part["size"] = ToJson(p.box_size);
    if (p.kind == PartKind::kClawBase) part["radius"] = p.radius;
    if (p.kind != PartKind::kMainBody && p.kind != PartKind::kClawBase) {
      part["axis"] = ToJson(p.axis);
      part["radius"] = p.radius;
      part["length"] = p.length;
    }
    total_mass += p.mass;
    parts.push_back(part);
  }
  nlohmann::json joints = nlohmann::json::array();
  for (const JointSpec& j : model.joints) {
    joints.push_back({{"name", j.name},
                      {"parent", model.parts[j.parent].name},
                      {"child", model.parts[j.child].name},
                      {"anchor", ToJson(j.anchor)},
                      {"axis", ToJson(j.axis)},
                      {"lo_degrees", Deg(j.lo)},
                      {"hi_degrees", Deg(j.hi)},
                      {"max_force", j.max_force}});
  }
  const PartSpec& body = model.parts[model.main_body];
  const Vec3 back{body.centre.x + model.back_sensor_local.x, body.centre.y + model.back_sensor_local.y,
                  body.centre.z + model.back_sensor_local.z};
  return {{"morphology", MorphologyName(model.morphology)},
          {"robot_mass", total_mass},
          {"parts", parts},
          {"joints", joints},
          {"back_sensor", ToJson(back)},
          {"target",
           {{"size", ToJson(model.target_size)},
            {"mass", model.target_mass},
            {"centre_at_d0", {model.target_x_at_zero, 0.0, model.target_size.z / 2}}}},
          {"genome_size",
           {{"standard", GenomeShape::For(model.morphology, NeuronLayout::kStandard).size()},
            {"compact", GenomeShape::For(model.morphology, NeuronLayout::kCompact).size()}}}};
}

nlohmann::json DescribeConstants(const ModelParameters& params) {
  using namespace world_constants;
  using namespace world_limits;
  nlohmann::json constants = {{"time_step", kTimeStep},
          {"gravity", kGravity},
          {"servo_gain", params.servo_gain},
          {"target_margin", kTargetMargin},
          {"strong_max_force", params.strong_max_force},
          {"claw_max_force", params.claw_max_force},
          {"joint_fudge_factor", kJointFudgeFactor},
          {"ground_friction", params.ground_friction},
          {"claw_friction", params.claw_friction},
          {"claw_rolling_friction", params.claw_rolling_friction},
          {"other_friction", kOtherFriction},
          {"max_contacts_per_pair", kMaxContactsPerPair},
          {"distance_sensor_range", kDistanceSensorRange},
          {"max_linear_speed", kMaxLinearSpeed},
          {"max_angular_speed", kMaxAngularSpeed},
          {"max_part_spread", kMaxPartSpread},
          {"max_travel", kMaxTravel},
          {"max_joint_gap", kMaxJointGap},
          {"still_linear_speed", params.still_linear_speed},
          {"still_angular_speed", params.still_angular_speed},
          {"still_target_change", params.still_target_change},
          {"still_window_steps", params.still_window_steps},
          {"success_back_distance", kSuccessBackDistance}};
  if (params.fitness_form != FitnessForm::kPerStep) constants["fitness_form"] = FitnessFormName(params.fitness_form);
  return constants;
}

std::string ModelFingerprint(const ModelParameters& params) {
  const nlohmann::json all = {{"quadruped", DescribeModel(BuildRobotModel(Morphology::kQuadruped, params))},
                              {"hexapod", DescribeModel(BuildRobotModel(Morphology::kHexapod, params))},
                              {"constants", DescribeConstants(params)},
                              {"rules_revision", kEvaluationRulesRevision}};
  Fnv1a64 hash;
  hash.Add(all.dump());
  return hash.Hex();
}

}  // namespace chainlab
