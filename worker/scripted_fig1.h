// The paper's Fig. 1 manoeuvre (Fig. 1a-g, the robot at d = 2.8 m), scripted as a probe of our world
// (issue 28): walk toward the target with the claw held up, stop when the claw tips' distance sensors
// say the target is near, lower the open claw around the standing target, close it, and swing it
// onto the back. Its inputs are only what an evolved controller has: the sensors and the step count
// (never the target's true position). It is a probe, not the model: its parameters are free, and
// `chainlab eval --scripted fig1 --probe NAME=VALUE` sets them (docs/results.md, "The Fig. 1 probe").
#pragma once

#include <string>
#include <string_view>

#include "common/morphology.h"
#include "common/status.h"
#include "worker/controller.h"
#include "worker/scripted_parts.h"

namespace chainlab {

// The steps that show the manoeuvre (as DefaultScriptedSteps for lift and walk, scripted.h): 15 s,
// time to walk 3 m (about 750 steps), lower the claw, grip and lift.
inline constexpr int kFig1DefaultSteps = 3000;

struct Fig1Parameters {
  // The walk: ScriptedWalk's trot (scripted.cc) at this frequency, hips and knees over this fraction
  // of their range around straight.
  double gait_hz = 1.0;
  double gait_amplitude = 1.0;
  // Steering while walking, with turn = steer·(D_left - D_right)/0.01: the left legs' stride is
  // scaled by 1 - turn and the right legs' by 1 + turn, each clamped to [0, 1] (0: no steering).
  double steer = 0.0;
  // The claw base's output while walking (0.791: 90 degrees, the claw vertical as in Fig. 1a; the
  // motors drive to 0.95 of the range, motors.cc).
  double claw_up = 0.791;
  // Once the claw is up (its rotation sensor within 0.02 of claw_up's angle), stop when the mean of
  // the two tip distance sensors reaches this (with the claw at 90 degrees, 0.662 is the reading of a
  // target at d = 0 from the robot's start pose).
  double near = 0.662;
  // After stopping: legs straight for settle steps, then the claw base eased down to 0 degrees over
  // lower steps with the pincers open, then the pincers closed for close steps, then the swing to
  // the top of the claw base's range (as the scripted lift).
  int settle_steps = 40;
  int lower_steps = 100;
  int close_steps = 60;
};

// Sets one parameter from "NAME=VALUE"; an unknown name, a malformed or out-of-range value is an
// error naming it (gait_hz > 0; steer >= 0; gait_amplitude, claw_up, near from 0 to 1; steps from 0
// to 100000).
Status SetFig1Parameter(Fig1Parameters& parameters, std::string_view assignment);
// "name=value,..." of every parameter, in Fig1Parameters' order (for tables and JSON).
std::string DescribeFig1Parameters(const Fig1Parameters& parameters);

// The probe's phases, in order; Fig1Controller::phase() says where it is.
enum class Fig1Phase { kWalk, kSettle, kLower, kClose, kSwing };
std::string_view Fig1PhaseName(Fig1Phase phase);

class Fig1Controller : public Controller {
 public:
  Fig1Controller(Morphology morphology, NeuronLayout layout, Fig1Parameters parameters);
  void Act(int step, const SensorValues& sensors, double dt, std::span<double> outputs) override;
  Fig1Phase phase() const { return phase_; }
  // The step at which the walk stopped (the tips said "near"), or -1 while it walks.
  int stop_step() const { return stop_step_; }

 private:
  scripted::Neurons n_;
  Fig1Parameters p_;
  double raised_reading_;  // the rotation sensor's reading with the claw at claw_up's angle
  scripted::OpenLoopGait gait_;
  Fig1Phase phase_ = Fig1Phase::kWalk;
  int stop_step_ = -1;
};

}  // namespace chainlab
