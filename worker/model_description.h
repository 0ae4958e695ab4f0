// The robot model and the evaluation's constants as data: for `chainlab model`, for the docs'
// renderer, and for the fingerprint by which master and workers check that they simulate the same
// world (a worker built with another model cannot join a campaign silently).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "worker/robot_model.h"

namespace chainlab {

// Bump when the evaluation's rules change in a way the constants below do not show (e.g. the step
// order or the fitness formula), so that the fingerprint changes with them. A database records the
// fingerprint, so a bump also keeps a campaign of the old model from being resumed by the new one.
// 2 (chainlab 0.2): glibc's libm choice pinned to the baseline code (common/numerics_pin.h), and a
//   run's draws keyed by its place (common/run_seeds.h): one model change, every lineage changed.
inline constexpr int kEvaluationRulesRevision = 2;

// Every part, joint, sensor and the target's placement of `model`.
nlohmann::json DescribeModel(const RobotModel& model);
// Every world, motor, contact, integrity and fitness constant, with the open choices `params` (a
// "fitness_form" entry only when it is not the default per-step form, so that the default's text,
// and with it its fingerprint, is what it was before the choices were open).
nlohmann::json DescribeConstants(const ModelParameters& params = {});
// A 64-bit FNV-1a hash (hex) of both models and the constants with the open choices `params`, and of
// kEvaluationRulesRevision: the defaults' is the build's fingerprint (Hello), each variant's its own.
std::string ModelFingerprint(const ModelParameters& params = {});

}  // namespace chainlab
