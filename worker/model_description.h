// The robot model and the evaluation's constants as data: for `chainlab model`, for the docs'
// renderer, and for the fingerprint by which master and workers check that they simulate the same
// world (a worker built with another model cannot join a campaign silently).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "worker/robot_model.h"

namespace chainlab {

// Bump when the evaluation's rules change in a way the constants below do not show (e.g. the step
// order or the fitness formula), so that the fingerprint changes with them.
inline constexpr int kEvaluationRulesRevision = 1;

// Every part, joint, sensor and the target's placement of `model`.
nlohmann::json DescribeModel(const RobotModel& model);
// Every world, motor, contact, integrity and fitness constant.
nlohmann::json DescribeConstants();
// A 64-bit FNV-1a hash (hex) of both models, the constants and kEvaluationRulesRevision.
std::string ModelFingerprint();

}  // namespace chainlab
