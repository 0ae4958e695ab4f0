#include "worker/scripted.h"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace chainlab {
namespace {

// Neuron indices of a layout (see motors.h).
struct Neurons {
  int legs;       // leg neurons 0 .. legs-1: hip, knee per leg, front to back, left before right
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

// An open-loop sinusoidal gait: a trot for the quadruped (diagonal legs in phase), a tripod for the
// hexapod; each knee lags its hip. The claw is raised out of the way.
class ScriptedWalk : public Controller {
 public:
  static constexpr double kFrequency = 1.5;   // Hz
  static constexpr double kAmplitude = 1.0;   // share of the joint range
  static constexpr double kKneeLag = std::numbers::pi / 2;

  ScriptedWalk(Morphology m, NeuronLayout layout) : n_(m, layout) {
    const int legs = LegCount(m);
    for (int leg = 0; leg < legs; ++leg) {
      const int row = leg / 2, side = leg % 2;
      phase_.push_back(((row + side) % 2) * std::numbers::pi);
    }
  }
  void Act(int step, const SensorValues&, double dt, std::span<double> o) override {
    const double t = step * dt;
    for (std::size_t leg = 0; leg < phase_.size(); ++leg) {
      const double a = 2 * std::numbers::pi * kFrequency * t + phase_[leg];
      o[2 * leg] = 0.5 + 0.5 * kAmplitude * std::sin(a);
      o[2 * leg + 1] = 0.5 + 0.5 * kAmplitude * std::sin(a - kKneeLag);
    }
    o[n_.claw_base] = 1.0;
    o[n_.arms] = 1.0;
    o[n_.tips] = 1.0;
  }

 private:
  Neurons n_;
  std::vector<double> phase_;
};

}  // namespace

Result<ScriptedBehaviour> ParseScriptedBehaviour(std::string_view name) {
  if (name == "lift") return ScriptedBehaviour::kLift;
  if (name == "walk") return ScriptedBehaviour::kWalk;
  return Status::InvalidArgument("unknown scripted controller '" + std::string(name) +
                                 "' (expected lift or walk)");
}

std::string_view ScriptedBehaviourName(ScriptedBehaviour behaviour) {
  return behaviour == ScriptedBehaviour::kLift ? "lift" : "walk";
}

int DefaultScriptedSteps(ScriptedBehaviour behaviour) {
  return behaviour == ScriptedBehaviour::kLift ? 400 : 4000;
}

std::unique_ptr<Controller> MakeScriptedController(ScriptedBehaviour behaviour, Morphology morphology,
                                                   NeuronLayout layout) {
  if (behaviour == ScriptedBehaviour::kLift) return std::make_unique<ScriptedLift>(morphology, layout);
  return std::make_unique<ScriptedWalk>(morphology, layout);
}

}  // namespace chainlab
