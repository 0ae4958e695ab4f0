// The six sensor values the controller reads at the start of each step, in the rulings' order.
#pragma once

#include <array>
#include <cmath>

#include "worker/robot_model.h"

namespace chainlab {

enum SensorIndex : int {
  kTouchLeft = 0,  // 1 while the left claw tip touches the target object, else 0
  kTouchRight = 1,
  kDistanceLeft = 2,  // D of the left claw tip's centre
  kDistanceRight = 3,
  kClawRotation = 4,  // claw-base hinge angle, (angle - lo) / (hi - lo): 0 .. 1 over its range
  kDistanceBack = 5,  // D of the sensor node on the main body's top face
};

using SensorValues = std::array<double, 6>;

// D = max(0, 1 - r / 5), with r the distance in metres from the sensor to the target's centre.
inline double DistanceSensor(double r) { return std::fmax(0.0, 1.0 - r / world_constants::kDistanceSensorRange); }

}  // namespace chainlab
