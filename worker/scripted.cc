#include "worker/scripted.h"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace chainlab {
namespace {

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
double HoldAtZero(double lo, double hi) { return -lo / (hi - lo); }

// Grip, then swing the claw base to the top of its range.
class ScriptedLift : public Controller {
 public:
  // Timing, in steps of 0.005 s.
  static constexpr int kCloseSteps = 60;  // close the pincers on the target for 0.3 s, then swing

  ScriptedLift(Morphology m, NeuronLayout layout) : n_(m, layout) {}
  void Act(int step, const SensorValues&, double, std::span<double> o) override {
    for (int i = 0; i < n_.legs; ++i) o[i] = 0.5;  // legs straight
    o[n_.claw_base] = step < kCloseSteps ? HoldAtZero(-1, 120) : 1.0;
    o[n_.arms] = 0.0;  // fully closed: the target stops the pincers
    o[n_.tips] = 0.0;
  }

 private:
  Neurons n_;
};

// An open-loop sinusoidal gait; each knee follows its hip with a lag. The quadruped trots
// (diagonal legs in phase); the hexapod moves its legs in rows, left and right together, the middle
// row half a cycle from the front and back rows. The claw is raised out of the way. The numbers
// come from a grid search over frequency, knee lag and phase pattern (docs/model.md).
class ScriptedWalk : public Controller {
 public:
  ScriptedWalk(Morphology m, NeuronLayout layout) : n_(m, layout) {
    const bool quadruped = m == Morphology::kQuadruped;
    frequency_ = 1.0;                                                     // Hz
    knee_lag_ = quadruped ? std::numbers::pi / 4 : std::numbers::pi / 2;  // radians
    for (int leg = 0; leg < LegCount(m); ++leg) {
      const int row = leg / 2, side = leg % 2;  // rows front to back; left, right
      phase_.push_back((quadruped ? (row + side) % 2 : row % 2) * std::numbers::pi);
    }
  }
  void Act(int step, const SensorValues&, double dt, std::span<double> o) override {
    const double t = step * dt;
    for (std::size_t leg = 0; leg < phase_.size(); ++leg) {
      const double a = 2 * std::numbers::pi * frequency_ * t + phase_[leg];
      o[2 * leg] = 0.5 + 0.5 * std::sin(a);                  // hip, over its whole range
      o[2 * leg + 1] = 0.5 + 0.5 * std::sin(a - knee_lag_);  // knee
    }
    o[n_.claw_base] = 1.0;
    o[n_.arms] = 1.0;
    o[n_.tips] = 1.0;
  }

 private:
  Neurons n_;
  double frequency_;
  double knee_lag_;
  std::vector<double> phase_;
};

// MakeLiftOnceGripped (scripted.h).
class LiftOnceGripped : public Controller {
 public:
  LiftOnceGripped(Controller& inner, Morphology m, NeuronLayout layout) : inner_(inner), n_(m, layout) {}
  void Act(int step, const SensorValues& sensors, double dt, std::span<double> o) override {
    if (!gripped_ && sensors[kTouchLeft] > 0.5 && sensors[kTouchRight] > 0.5) {
      gripped_ = true;
      inner_.Act(step, sensors, dt, o);
      legs_.assign(o.begin(), o.begin() + n_.legs);
    }
    if (!gripped_) return inner_.Act(step, sensors, dt, o);
    for (int i = 0; i < n_.legs; ++i) o[i] = legs_[static_cast<std::size_t>(i)];
    o[n_.claw_base] = 1.0;
    o[n_.arms] = 0.0;
    o[n_.tips] = 0.0;
  }

 private:
  Controller& inner_;
  Neurons n_;
  bool gripped_ = false;
  std::vector<double> legs_;
};

}  // namespace

std::unique_ptr<Controller> MakeLiftOnceGripped(Controller& inner, Morphology morphology, NeuronLayout layout) {
  return std::make_unique<LiftOnceGripped>(inner, morphology, layout);
}

Result<ScriptedBehaviour> ParseScriptedBehaviour(std::string_view name) {
  if (name == "lift") return ScriptedBehaviour::kLift;
  if (name == "walk") return ScriptedBehaviour::kWalk;
  return Status::InvalidArgument("unknown scripted controller '" + std::string(name) + "' (expected lift or walk)");
}

std::string_view ScriptedBehaviourName(ScriptedBehaviour behaviour) {
  return behaviour == ScriptedBehaviour::kLift ? "lift" : "walk";
}

int DefaultScriptedSteps(ScriptedBehaviour behaviour) { return behaviour == ScriptedBehaviour::kLift ? 400 : 4000; }

std::unique_ptr<Controller> MakeScriptedController(ScriptedBehaviour behaviour, Morphology morphology,
                                                   NeuronLayout layout) {
  if (behaviour == ScriptedBehaviour::kLift) return std::make_unique<ScriptedLift>(morphology, layout);
  return std::make_unique<ScriptedWalk>(morphology, layout);
}

}  // namespace chainlab
