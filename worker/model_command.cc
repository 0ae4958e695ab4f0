#include "worker/model_command.h"

#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "common/genome.h"
#include "worker/robot_model.h"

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

nlohmann::json ModelJson(const RobotModel& model) {
  nlohmann::json parts = nlohmann::json::array();
  double total_mass = 0;
  for (const PartSpec& p : model.parts) {
    nlohmann::json part = {{"name", p.name}, {"shape", PartKindName(p.kind)}, {"centre", ToJson(p.centre)},
                           {"mass", p.mass}};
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
          {"target", {{"size", ToJson(model.target_size)}, {"mass", model.target_mass},
                      {"centre_at_d0", {model.target_x_at_zero, 0.0, model.target_size.z / 2}}}},
          {"genome_size", {{"standard", GenomeShape::For(model.morphology, NeuronLayout::kStandard).size()},
                           {"compact", GenomeShape::For(model.morphology, NeuronLayout::kCompact).size()}}}};
}

}  // namespace

void AddModelCommand(CLI::App& app, int* exit_code) {
  auto morphology = std::make_shared<std::string>("quadruped");
  CLI::App* cmd = app.add_subcommand("model", "Print the robot model of a morphology as JSON");
  cmd->add_option("--morphology", *morphology, "quadruped or hexapod")->capture_default_str();
  cmd->callback([morphology, exit_code] {
    auto m = ParseMorphology(*morphology);
    if (!m.ok()) {
      std::cerr << "chainlab model: error: " << m.status().message() << "\n";
      *exit_code = 2;
      return;
    }
    std::cout << ModelJson(RobotModelFor(m.value())).dump(2) << "\n";
    *exit_code = 0;
  });
}

}  // namespace chainlab
