#include "worker/scripted.h"

#include <string>
#include <vector>

#include "worker/fitness.h"
#include "worker/scripted_parts.h"

namespace chainlab {
namespace {

using scripted::HoldAtZero;
using scripted::Neurons;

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

// The open-loop gait (scripted_parts.h) over the legs' whole range, the claw raised out of the way.
class ScriptedWalk : public Controller {
 public:
  ScriptedWalk(Morphology m, NeuronLayout layout) : n_(m, layout), gait_(m, 1.0) {}
  void Act(int step, const SensorValues&, double dt, std::span<double> o) override {
    gait_.LegOutputs(step * dt, 1.0, 1.0, o);
    o[n_.claw_base] = 1.0;
    o[n_.arms] = 1.0;
    o[n_.tips] = 1.0;
  }

 private:
  Neurons n_;
  scripted::OpenLoopGait gait_;
};

// MakeLiftOnceGripped (scripted.h).
class LiftOnceGripped : public Controller {
 public:
  LiftOnceGripped(Controller& inner, Morphology m, NeuronLayout layout) : inner_(inner), n_(m, layout) {}
  void Act(int step, const SensorValues& sensors, double dt, std::span<double> o) override {
    if (!gripped_ && BothTipsTouch(sensors)) {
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
  return Status::InvalidArgument("unknown scripted controller '" + std::string(name) + "' (expected lift or walk; fig1 is scripted_fig1.h's)");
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
