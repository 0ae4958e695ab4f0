#include "worker/evaluate.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <optional>

#include "worker/fitness.h"
#include "worker/motors.h"
#include "worker/ode_runtime.h"

namespace chainlab {
namespace {

double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Adds the wall time since the last Lap() to one of the profile's buckets; free when off.
class Stopwatch {
 public:
  explicit Stopwatch(bool on) : on_(on) { Lap(nullptr); }
  void Lap(double* bucket) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    if (bucket != nullptr) *bucket += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point last_;
};

// `steps_off`: per foot, the steps since its lower leg last touched the ground (updated here).
void RecordRow(const RobotModel& model, const RobotWorld& world, int step, const SensorValues& sensors,
               const std::vector<double>& desired, std::vector<int>& steps_off, Trace& trace) {
  Trace::Row row{step, sensors, desired, {}, {}};
  row.poses.reserve(world.body_count());
  for (int b = 0; b < world.body_count(); ++b) row.poses.push_back(world.Pose(b));
  std::size_t foot = 0;
  for (std::size_t p = 0; p < model.parts.size(); ++p) {
    if (model.parts[p].kind != PartKind::kLowerLeg) continue;
    steps_off[foot] = world.OnGround(static_cast<int>(p)) ? 0 : steps_off[foot] + 1;
    row.foot_contacts.push_back(steps_off[foot] < kFootContactHoldSteps);
    ++foot;
  }
  trace.rows.push_back(std::move(row));
}

}  // namespace

EvaluationResult Simulate(Morphology morphology, NeuronLayout layout, Controller& controller, double target_distance,
                          int steps, std::uint64_t seed, TouchRule touch, const SimulationOptions& options) {
  return Simulate(RobotModelFor(morphology), layout, controller, target_distance, steps, seed, touch, options);
}

EvaluationResult Simulate(const RobotModel& model, NeuronLayout layout, Controller& controller, double target_distance,
                          int steps, std::uint64_t seed, TouchRule touch, const SimulationOptions& options) {
  const double cpu_start = ThreadCpuSeconds();
  const ModelParameters& params = model.params;
  const MotorMap motors(model, layout);
  EvaluationProfile scratch;
  EvaluationProfile& profile = options.profile ? *options.profile : scratch;
  Stopwatch watch(options.profile != nullptr);

  EvaluationResult result;
  OdeMessageLog messages;
  ScopedOdeMessageLog route_messages(&messages);
  dRandSetSeed(static_cast<unsigned long>(seed));  // ODE's only global state we depend on

  if (options.trace) {
    options.trace->body_names.clear();
    for (const PartSpec& part : model.parts) options.trace->body_names.push_back(part.name);
    options.trace->body_names.push_back("target");
    options.trace->joint_names.clear();
    for (const JointSpec& joint : model.joints) options.trace->joint_names.push_back(joint.name);
    options.trace->foot_names.clear();
    for (const PartSpec& part : model.parts) {
      if (part.kind == PartKind::kLowerLeg) options.trace->foot_names.push_back(part.name);
    }
    options.trace->rows.clear();
  }

  {
    RobotWorld world(model, target_distance, touch);
    const double start_x = world.MainBodyX();
    std::vector<double> outputs(motors.neurons(), 0.5);
    std::vector<double> desired(motors.joints(), 0.0);
    std::vector<double> previous_desired(motors.joints(), 0.0);
    FitnessTracker fitness(params.fitness_form);
    int still_steps = 0;
    std::vector<int> steps_off(options.trace ? options.trace->foot_names.size() : 0, kFootContactHoldSteps);
    watch.Lap(&profile.build_seconds);

    try {
      for (int step = 0; step < steps; ++step) {
        // 1. Sense, and score what was sensed.
        const SensorValues sensors = world.ReadSensors();
        fitness.Observe(sensors, step);
        // 2. Update the controller once; 3. set the motors.
        controller.Act(step, sensors, world_constants::kTimeStep, outputs);
        motors.DesiredAngles(outputs, desired);
        world.DriveMotors(desired);
        if (options.trace) RecordRow(model, world, step, sensors, desired, steps_off, *options.trace);
        if (options.inject_fault) options.inject_fault(world, step);
        watch.Lap(&profile.own_seconds);
        // 4. Step the world.
        world.Collide();
        watch.Lap(&profile.collide_seconds);
        world.Advance();
        watch.Lap(&profile.step_seconds);
        ++result.steps_simulated;
        if (options.after_step) options.after_step(step);
        // 5. Stop on an explosion, or when the robot has stopped moving before succeeding.
        if (auto explosion = world.Explosion()) {
          result.exploded = true;
          result.explosion = *explosion;
          break;
        }
        // Still: every body at rest and the controller's commands steady (a controller still
        // changing its targets has not ceased to move, it is about to move).
        bool steady = step > 0;
        for (std::size_t j = 0; j < desired.size(); ++j) {
          steady = steady && std::fabs(desired[j] - previous_desired[j]) < params.still_target_change;
        }
        previous_desired = desired;
        still_steps = steady && world.IsStill() ? still_steps + 1 : 0;
        watch.Lap(&profile.own_seconds);
        if (still_steps >= params.still_window_steps && !fitness.success()) {
          result.early_stopped = true;
          break;
        }
      }
    } catch (const OdeFatalError& error) {
      world.MarkBroken();
      result.exploded = true;
      result.explosion = error.what();
    }
    profile.steps += result.steps_simulated;

    result.fitness = result.exploded ? 0.0 : fitness.fitness();
    result.success = !result.exploded && fitness.success();
    result.first_success_step = result.success ? fitness.first_success_step() : -1;
    result.displacement = world.MainBodyX() - start_x;
    if (!std::isfinite(result.displacement)) result.displacement = 0.0;
    watch.Lap(nullptr);
  }
  watch.Lap(&profile.build_seconds);
  result.ode_messages = messages.count;
  result.cpu_seconds = ThreadCpuSeconds() - cpu_start;
  return result;
}

Result<EvaluationResult> Evaluate(const EvaluationInput& input, const SimulationOptions& options) {
  if (Status ode = InitOde(); !ode.ok()) return ode;
  const GenomeShape shape = GenomeShape::For(input.morphology, input.rules.layout);
  if (Status valid = ValidateGenome(input.genome, shape, input.rules.ranges); !valid.ok()) {
    return Status::InvalidArgument(std::string(MorphologyName(input.morphology)) + " (" +
                                   std::string(NeuronLayoutName(input.rules.layout)) + " layout): " + valid.message());
  }
  if (!std::isfinite(input.target_distance) || input.target_distance < 0) {
    return Status::InvalidArgument("target distance must be a finite number >= 0, got " +
                                   std::to_string(input.target_distance));
  }
  if (input.steps < 1) {
    return Status::InvalidArgument("evaluation steps must be >= 1, got " + std::to_string(input.steps));
  }
  CtrnnController controller(input.genome, input.rules.integrator);
  std::optional<RobotModel> built;  // for other choices than the defaults, without options.models
  const RobotModel& model = input.model == ModelParameters{} ? RobotModelFor(input.morphology)
                            : options.models                 ? options.models->For(input.morphology, input.model)
                                                             : built.emplace(BuildRobotModel(input.morphology, input.model));
  return Simulate(model, input.rules.layout, controller, input.target_distance, input.steps, input.seed,
                  input.rules.touch, options);
}

Status WriteTraceCsv(const Trace& trace, const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr) return Status::IoError("cannot write trace file '" + path + "'");
  std::fprintf(file, "step,time,touch_left,touch_right,distance_left,distance_right,claw_rotation,distance_back");
  for (const std::string& joint : trace.joint_names) std::fprintf(file, ",desired_%s", joint.c_str());
  for (const std::string& body : trace.body_names) {
    for (const char* c : {"x", "y", "z", "qw", "qx", "qy", "qz"}) std::fprintf(file, ",%s_%s", body.c_str(), c);
  }
  for (const std::string& foot : trace.foot_names) std::fprintf(file, ",contact_%s", foot.c_str());
  std::fprintf(file, "\n");
  for (const Trace::Row& row : trace.rows) {
    std::fprintf(file, "%d,%.17g", row.step, row.step * world_constants::kTimeStep);
    for (double s : row.sensors) std::fprintf(file, ",%.17g", s);
    for (double a : row.desired_angles) std::fprintf(file, ",%.17g", a);
    for (const BodyPose& pose : row.poses) {
      for (double p : pose.position) std::fprintf(file, ",%.17g", p);
      for (double q : pose.quaternion) std::fprintf(file, ",%.17g", q);
    }
    for (char contact : row.foot_contacts) std::fprintf(file, ",%d", contact ? 1 : 0);
    std::fprintf(file, "\n");
  }
  const bool failed = std::ferror(file) != 0;
  if (std::fclose(file) != 0 || failed) return Status::IoError("error writing trace file '" + path + "'");
  return Status::Ok();
}

}  // namespace chainlab
