// One evaluation: a plain function from (morphology, genome, target distance, evaluation steps,
// seed) to its result. No files, no globals: the worker process, `chainlab eval` and the tests all
// call Evaluate(); the scripted controllers go through Simulate(), which Evaluate() is built on.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/ctrnn.h"
#include "common/genome.h"
#include "common/morphology.h"
#include "common/status.h"
#include "worker/controller.h"
#include "worker/robot_world.h"

namespace chainlab {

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
};

struct EvaluationResult {
  double fitness = 0.0;          // max over steps of the step score; 0 if exploded
  bool success = false;          // Success(): both tips touch and D_back > 0.825 at one step
  int first_success_step = -1;   // 0-based step of the first success, -1 if none
  int steps_simulated = 0;       // physics steps taken (fewer than asked if stopped early)
  bool early_stopped = false;    // the robot stopped moving before succeeding
  bool exploded = false;         // the simulation blew up; see explosion
  std::string explosion;         // what blew up, empty if nothing did
  double displacement = 0.0;     // forward (x) displacement of the main body's centre, m
  double cpu_seconds = 0.0;      // this thread's CPU time spent on the evaluation
  int ode_messages = 0;          // ODE's warnings during the evaluation (e.g. LCP internal error)
};

// One row per step, recorded on request: what was read, what was commanded, where every body was
// (the poses at the moment the sensors were read, before the step's physics).
struct Trace {
  std::vector<std::string> body_names;   // robot parts in model order, then "target"
  std::vector<std::string> joint_names;  // in motor order
  struct Row {
    int step;
    SensorValues sensors;
    std::vector<double> desired_angles;  // radians, per joint
    std::vector<BodyPose> poses;         // per body
  };
  std::vector<Row> rows;
};
// Writes a trace as CSV with a header row (docs/model.md lists the columns).
Status WriteTraceCsv(const Trace& trace, const std::string& path);

// Where an evaluation's time goes, summed over evaluations (bench/).
struct EvaluationProfile {
  double build_seconds = 0;     // world build and teardown
  double collide_seconds = 0;   // ODE's collision detection, our near callback included
  double step_seconds = 0;      // dWorldStep
  double own_seconds = 0;       // sensors, controller, motors, fitness, integrity checks
  long steps = 0;
};

struct SimulationOptions {
  Trace* trace = nullptr;                // if set, filled with one row per step
  EvaluationProfile* profile = nullptr;  // if set, timings are added to it
  // Fault injection for tests only: if set, called every step after the motors are set and before
  // the world steps, with the world and the 0-based step.
  std::function<void(RobotWorld&, int)> inject_fault;
};

// Runs `controller` on the robot of `morphology` for up to `steps` steps with the target at
// target_distance. REQUIRES: InitOde() succeeded, steps >= 1, target_distance finite and >= 0.
EvaluationResult Simulate(Morphology morphology, NeuronLayout layout, Controller& controller,
                          double target_distance, int steps, std::uint64_t seed, TouchRule touch,
                          const SimulationOptions& options = {});

// Validates the input (genome size and genes, distance, steps; each error names the problem), then
// simulates the genome's CTRNN. Also fails if ODE cannot be initialised in double precision.
Result<EvaluationResult> Evaluate(const EvaluationInput& input, const SimulationOptions& options = {});

}  // namespace chainlab
