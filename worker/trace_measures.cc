#include "worker/trace_measures.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "worker/fitness.h"
#include "worker/sensors.h"

namespace chainlab {
namespace {

constexpr double kRadiansToDegrees = 57.29577951308232;

}  // namespace

// The angle (degrees) between a body's z axis and the world's vertical, from its ODE quaternion.
double TiltDegrees(const BodyPose& pose) {
  const double x = pose.quaternion[1], y = pose.quaternion[2];
  const double up = std::clamp(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0);
  return std::acos(up) * kRadiansToDegrees;
}

nlohmann::json MeasureTrace(const Trace& trace, const EvaluationResult& r) {
  int grip_steps = 0, touch_steps = 0, first_grip = -1, max_back_step = -1;
  double max_back_gripping = 0, max_back = 0, max_reach = 0, target_moved = 0, target_tilt = 0, body_tilt = 0;
  double walked_before_grip = 0, claw_at_max_back = 0, body_tilt_at_max_back = 0;
  // The target up to the first step both tips touch it (that step included): whether the grip found
  // it standing. A full swing of a gripped target turns it by about 105 degrees, so its tilt over the
  // whole evaluation cannot tell a toppled target gripped from an upright one lifted.
  double tilt_before_grip = 0, moved_before_grip = 0;
  std::optional<double> tilt_at_grip, moved_at_grip;
  const BodyPose& target0 = trace.rows.front().poses.back();
  const BodyPose& body0 = trace.rows.front().poses.front();
  for (const Trace::Row& row : trace.rows) {
    const SensorValues& s = row.sensors;
    const BodyPose& target = row.poses.back();
    const BodyPose& body = row.poses.front();
    const bool gripping = BothTipsTouch(s);
    touch_steps += s[kTouchLeft] > 0.5 || s[kTouchRight] > 0.5;
    max_reach = std::max(max_reach, std::max(s[kDistanceLeft], s[kDistanceRight]));
    max_back = std::max(max_back, s[kDistanceBack]);
    // How far the target is pushed over the ground and how far it tips, at this step.
    const double moved = std::hypot(target.position[0] - target0.position[0], target.position[1] - target0.position[1]);
    const double tilt = TiltDegrees(target);
    target_moved = std::max(target_moved, moved);
    target_tilt = std::max(target_tilt, tilt);
    body_tilt = std::max(body_tilt, TiltDegrees(body));
    if (first_grip < 0) {
      tilt_before_grip = std::max(tilt_before_grip, tilt);
      moved_before_grip = std::max(moved_before_grip, moved);
    }
    if (!gripping) continue;
    ++grip_steps;
    if (first_grip < 0) {
      first_grip = row.step;
      walked_before_grip = body.position[0] - body0.position[0];
      tilt_at_grip = tilt;
      moved_at_grip = moved;
    }
    if (s[kDistanceBack] > max_back_gripping) {
      max_back_gripping = s[kDistanceBack];
      max_back_step = row.step;
      claw_at_max_back = s[kClawRotation];
      body_tilt_at_max_back = TiltDegrees(body);
    }
  }
  return {{"fitness", r.fitness},
          {"success", r.success},
          {"steps", r.steps_simulated},
          {"early_stopped", r.early_stopped},
          {"exploded", r.exploded},
          {"max_reach", max_reach},
          {"touch_steps", touch_steps},
          {"grip_steps", grip_steps},
          {"first_grip_step", first_grip},
          {"walked_before_grip", walked_before_grip},
          {"max_back_gripping", max_back_gripping},
          {"max_back_step", max_back_step},
          {"claw_at_max_back", claw_at_max_back},
          {"body_tilt_at_max_back", body_tilt_at_max_back},
          {"max_back", max_back},
          {"target_moved", target_moved},
          {"target_tilt", target_tilt},
          {"target_tilt_before_grip", tilt_before_grip},
          {"target_moved_before_grip", moved_before_grip},
          {"target_tilt_at_grip", tilt_at_grip ? nlohmann::json(*tilt_at_grip) : nlohmann::json(nullptr)},
          {"target_moved_at_grip", moved_at_grip ? nlohmann::json(*moved_at_grip) : nlohmann::json(nullptr)},
          {"body_tilt", body_tilt},
          {"displacement", r.displacement}};
}

}  // namespace chainlab
