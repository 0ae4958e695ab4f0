// What a trace (evaluate.h) shows about a grip and a lift: whether and when both claw tips hold the
// target, how high the lift gets while they do, how far the target was pushed and how much it tipped
// (over the whole evaluation, and up to and at the first grip), the body's tilt, how far the body
// walked before gripping. `chainlab children` writes it per child (analysis/plateau.py documents
// every key); `chainlab eval --scripted fig1 --json` per probe evaluation.
#pragma once

#include <nlohmann/json.hpp>

#include "common/evaluation.h"
#include "worker/evaluate.h"

namespace chainlab {

// The angle (degrees) between a body's z axis and the world's vertical, from its ODE quaternion.
double TiltDegrees(const BodyPose& pose);

// The measures of one evaluation's trace and result. REQUIRES: trace has at least one row.
nlohmann::json MeasureTrace(const Trace& trace, const EvaluationResult& result);

}  // namespace chainlab
