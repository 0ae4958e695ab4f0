// One evaluation: a plain function from (morphology, genome, target distance, evaluation steps,
// seed) to its result (the types of common/evaluation.h, the contract the master shares). No files,
// no globals: the evaluator process, `chainlab eval`, `chainlab replay` and the tests all call
// Evaluate(); the scripted controllers go through Simulate(), which Evaluate() is built on.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/ctrnn.h"
#include "common/evaluation.h"
#include "common/genome.h"
#include "common/morphology.h"
#include "common/status.h"
#include "worker/controller.h"
#include "worker/robot_model.h"
#include "worker/robot_world.h"

namespace chainlab {

// One row per step, recorded on request: what was read, what was commanded, where every body was
// (the poses at the moment the sensors were read, before the step's physics).
struct Trace {
  std::vector<std::string> body_names;   // robot parts in model order, then "target"
  std::vector<std::string> joint_names;  // in motor order
  std::vector<std::string> foot_names;   // the lower legs, in model order: whose ground contact is a foot's
  struct Row {
    int step;
    SensorValues sensors;
    std::vector<double> desired_angles;  // radians, per joint
    std::vector<BodyPose> poses;         // per body
    std::vector<char> foot_contacts;     // per foot: 1 if down (kFootContactHoldSteps)
  };
  std::vector<Row> rows;
};
// A foot is down at a step if its lower leg touched the ground (ODE's contacts) in that step or the
// two before: a capsule resting on the ground loses its contact for a step or two now and then, and a
// footfall figure should show steps, not that chatter. Computed here once; the report and the
// dashboard draw it from the trace.
inline constexpr int kFootContactHoldSteps = 3;

// Writes a trace as CSV with a header row (docs/model.md lists the columns).
Status WriteTraceCsv(const Trace& trace, const std::string& path);

// Where an evaluation's time goes, summed over evaluations (bench/).
struct EvaluationProfile {
  double build_seconds = 0;    // world build and teardown
  double collide_seconds = 0;  // ODE's collision detection, our near callback included
  double step_seconds = 0;     // dWorldStep
  double own_seconds = 0;      // sensors, controller, motors, fitness, integrity checks
  long steps = 0;
};

struct SimulationOptions {
  Trace* trace = nullptr;                // if set, filled with one row per step
  EvaluationProfile* profile = nullptr;  // if set, timings are added to it
  // Fault injection for tests only: if set, called every step after the motors are set and before
  // the world steps, with the world and the 0-based step.
  std::function<void(RobotWorld&, int)> inject_fault;
  // If set, called after every step with the 0-based step: the evaluator peer keeps its heartbeats
  // going from it during an evaluation of any length.
  std::function<void(int)> after_step;
  // If set, Evaluate takes the robot of a variant's open choices from it (built once per variant);
  // unset, it builds one for each evaluation of other choices than the defaults.
  RobotModels* models = nullptr;
};

// Runs `controller` on `model` for up to `steps` steps with the target at target_distance, its
// early stop and fitness form those of model.params. REQUIRES: InitOde() succeeded, steps >= 1,
// target_distance finite and >= 0.
EvaluationResult Simulate(const RobotModel& model, NeuronLayout layout, Controller& controller, double target_distance,
                          int steps, std::uint64_t seed, TouchRule touch, const SimulationOptions& options = {});
// The same on the robot of `morphology` with the default open choices.
EvaluationResult Simulate(Morphology morphology, NeuronLayout layout, Controller& controller, double target_distance,
                          int steps, std::uint64_t seed, TouchRule touch, const SimulationOptions& options = {});

// Validates the input (genome size and genes, distance, steps; each error names the problem), then
// simulates the genome's CTRNN on the robot of input.morphology with input.model's open choices.
// Also fails if ODE cannot be initialised in double precision.
Result<EvaluationResult> Evaluate(const EvaluationInput& input, const SimulationOptions& options = {});

}  // namespace chainlab
