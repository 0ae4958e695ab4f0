// What the scripted controllers (scripted.h, scripted_fig1.h) share: the neuron indices of a layout,
// the output that holds a joint at 0 degrees, and the open-loop gait of the scripted walk.
#pragma once

#include <cmath>
#include <numbers>
#include <span>
#include <vector>

#include "common/morphology.h"

namespace chainlab::scripted {

// Neuron indices of a layout (see motors.h).
struct Neurons {
  int legs;  // leg neurons 0 .. legs-1: hip, knee per leg, front to back, left before right
  int claw_base;
  int arms;
  int tips;
  Neurons(Morphology m, NeuronLayout layout)
      : legs(LegCount(m) * kMotorsPerLeg),
        claw_base(legs),
        arms(legs + 1),
        tips(layout == NeuronLayout::kStandard ? legs + 2 : legs + 1) {}
};

// The output that holds a joint of range [lo, hi] at angle 0.
inline double HoldAtZero(double lo, double hi) { return -lo / (hi - lo); }

// An open-loop sinusoidal gait; each knee follows its hip with a lag. The quadruped trots
// (diagonal legs in phase); the hexapod moves its legs in rows, left and right together, the middle
// row half a cycle from the front and back rows. The numbers come from a grid search over frequency,
// knee lag and phase pattern (docs/model.md).
class OpenLoopGait {
 public:
  OpenLoopGait(Morphology m, double frequency_hz) : frequency_(frequency_hz) {
    const bool quadruped = m == Morphology::kQuadruped;
    knee_lag_ = quadruped ? std::numbers::pi / 4 : std::numbers::pi / 2;  // radians
    for (int leg = 0; leg < LegCount(m); ++leg) {
      const int row = leg / 2, side = leg % 2;  // rows front to back; left, right
      phase_.push_back((quadruped ? (row + side) % 2 : row % 2) * std::numbers::pi);
    }
  }
  // Writes the leg outputs for time t (s): each hip and knee swings about straight (0.5) over
  // `left` (left legs) or `right` (right legs) times half its range; 1, 1 is the whole range.
  void LegOutputs(double t, double left, double right, std::span<double> o) const {
    for (std::size_t leg = 0; leg < phase_.size(); ++leg) {
      const double a = 2 * std::numbers::pi * frequency_ * t + phase_[leg];
      const double amplitude = 0.5 * (leg % 2 == 0 ? left : right);
      o[2 * leg] = 0.5 + amplitude * std::sin(a);                  // hip
      o[2 * leg + 1] = 0.5 + amplitude * std::sin(a - knee_lag_);  // knee
    }
  }

 private:
  double frequency_;
  double knee_lag_;
  std::vector<double> phase_;
};

}  // namespace chainlab::scripted
