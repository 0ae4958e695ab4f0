// The contract between master and worker: what one evaluation is given (EvaluationInput) and what
// it answers (EvaluationResult), and the bounds every honest result lies within. The worker computes
// results (worker/evaluate.h); the master checks and applies them (master/); the wire carries them
// (proto/evaluation_wire.h). Nothing here simulates: this header needs neither ODE nor ZeroMQ.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "common/genome.h"
#include "common/integrator.h"
#include "common/model_parameters.h"
#include "common/morphology.h"
#include "common/status.h"

namespace chainlab {

// What a claw tip's touch sensor responds to (configurable ruling; kTargetOnly is the default).
enum class TouchRule { kTargetOnly, kAnyObject };

// The configurable rulings that change what an evaluation computes (defaults are the rulings').
struct EvaluationRules {
  NeuronLayout layout = NeuronLayout::kStandard;
  Integrator integrator = Integrator::kRungeKutta4;
  TouchRule touch = TouchRule::kTargetOnly;
  GeneRanges ranges = PaperRanges();  // what a valid genome's genes lie in
};

struct EvaluationInput {
  Morphology morphology = Morphology::kQuadruped;
  Genome genome{GenomeShape{}};
  double target_distance = 0.0;  // m beyond the d = 0 placement; >= 0
  int steps = 100;               // evaluation time t, in steps of 0.005 s; >= 1
  std::uint64_t seed = 0;        // ODE's own generator (dRandSetSeed) is set from it
  EvaluationRules rules;
  ModelParameters model;  // the model's open choices: a campaign variant's (the defaults without one)
};

struct EvaluationResult {
  double fitness = 0.0;         // max over steps of the step score; 0 if exploded
  bool success = false;         // Success(): both tips touch and D_back > 0.825 at one step
  int first_success_step = -1;  // 0-based step of the first success, -1 if none
  int steps_simulated = 0;      // physics steps taken (fewer than asked if stopped early)
  bool early_stopped = false;   // the robot stopped moving before succeeding
  bool exploded = false;        // the simulation blew up; see explosion
  std::string explosion;        // what blew up, empty if nothing did
  double displacement = 0.0;    // forward (x) displacement of the main body's centre, m
  double cpu_seconds = 0.0;     // this thread's CPU time spent on the evaluation
  int ode_messages = 0;         // ODE's warnings during the evaluation (e.g. LCP internal error)
};

// The fitness rules' bounds (worker/fitness.h computes them; the master checks results against
// them). A step scores D_left * D_right (each D in [0, 1]) unless both tips touch, then 1 + D_back;
// the fitness is the maximum step score, so it lies in [kFitnessMin, kFitnessMax].
inline constexpr double kFitnessMin = 0.0;
inline constexpr double kFitnessMax = 2.0;
// Success(): at one step both tips touch and D_back > kSuccessBackDistance (the rulings' 0.825).
inline constexpr double kSuccessBackDistance = 0.825;
// The step score of a success is 1 + D_back > 1 + kSuccessBackDistance: the fitness threshold a
// success implies (docs/model.md derives it; common/result_rules.h checks it).
inline constexpr double kSuccessFitness = 1.0 + kSuccessBackDistance;

// An evaluation stops early once the robot has been still (every body at rest, the controller's
// commands steady) for ModelParameters::still_window_steps consecutive steps before succeeding
// (50, 0.25 s, by default). So an early-stopped evaluation simulated more steps than that.

// "target" / "any", and its parser (errors name the bad input).
std::string_view TouchRuleName(TouchRule rule);
Result<TouchRule> ParseTouchRule(std::string_view name);

}  // namespace chainlab
