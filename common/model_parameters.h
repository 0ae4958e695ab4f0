// The model's open choices as values: what the paper leaves open and chainlab had to choose (where
// the back sensor sits, where the claw is mounted, the pincers' rest opening, frictions, servo gain
// and forces, the early-stop rule, the fitness form). The defaults are the model's as it has been
// since model 0.2; a campaign's variants (docs/config.md, "Variants") set other values, one per
// variant, and campaign/open_choices.h names each, with its unit, range and why it is open.
// Plain values: the worker builds its robot from them (worker/robot_model.h), the master checks
// results against them (common/result_rules.h), the wire carries them (proto/evaluation_wire.h).
#pragma once

#include <string_view>

#include "common/status.h"

namespace chainlab {

// How an evaluation's fitness is computed (docs/model.md, "One evaluation").
enum class FitnessForm {
  // The original code's rule (rulings.md): each step scores 1 + D_back if both tips touch, else
  // D_left * D_right; the fitness is the maximum step score.
  kPerStep,
  // Eqn 3 as the paper prints it: if both tips touched at some step, 1 + the maximum of D_back over
  // every step of the evaluation (before the touch too); else the maximum of D_left * D_right.
  kEqn3,
};
std::string_view FitnessFormName(FitnessForm form);  // "per_step", "eqn3"
Result<FitnessForm> ParseFitnessForm(std::string_view name);

struct ModelParameters {
  // The back sensor, on the main body's top face and centre line: this far ahead of its centre, m.
  double back_sensor_x = 1.2;
  // The claw base's centre in the main body's frame, m: ahead of its centre, and above (negative:
  // below) it. Default: just ahead of the front edge (3.0 / 2 + the base's radius 0.1), 0.45 below.
  double claw_base_x = 3.0 / 2 + 0.1;
  double claw_base_z = -0.45;
  // Each claw arm's rest direction, outward from straight ahead, degrees.
  double arm_open_degrees = 45;
  // Coulomb friction of the claw's arms and tips on the target, and their rolling friction (rho).
  double claw_friction = 1.0;
  double claw_rolling_friction = 1.0;
  // Coulomb friction of the robot and the target on the ground.
  double ground_friction = 1.0;
  // The servos: dParamVel = gain * (desired - current) in 1/s, dParamFMax in N m.
  double servo_gain = 5.0;
  double strong_max_force = 200.0;  // legs and claw base
  double claw_max_force = 50.0;     // claw arms and tips
  // Early stop: every body slower than these (m/s, rad/s) and every command changing less than
  // still_target_change rad per step, for still_window_steps consecutive steps before a success.
  double still_linear_speed = 0.01;
  double still_angular_speed = 0.05;
  double still_target_change = 1e-4;
  int still_window_steps = 50;
  FitnessForm fitness_form = FitnessForm::kPerStep;

  bool operator==(const ModelParameters&) const = default;
};

}  // namespace chainlab
