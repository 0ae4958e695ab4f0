#include "proto/evaluation_wire.h"

#include <cmath>
#include <cstring>

namespace chainlab {

Result<EvaluationInput> FromWire(const wire::EvaluationItem& item) {
  EvaluationInput input;
  switch (item.morphology()) {
    case wire::QUADRUPED: input.morphology = Morphology::kQuadruped; break;
    case wire::HEXAPOD: input.morphology = Morphology::kHexapod; break;
    default:
      return Status::InvalidArgument("evaluation " + std::to_string(item.evaluation_id()) + ": unknown morphology " +
                                     std::to_string(item.morphology()));
  }
  const wire::EvaluationRules& rules = item.rules();
  input.rules.layout = rules.layout() == wire::LAYOUT_COMPACT ? NeuronLayout::kCompact : NeuronLayout::kStandard;
  input.rules.integrator =
      rules.integrator() == wire::INTEGRATOR_EULER ? Integrator::kForwardEuler : Integrator::kRungeKutta4;
  input.rules.touch = rules.touch() == wire::TOUCH_ANY_OBJECT ? TouchRule::kAnyObject : TouchRule::kTargetOnly;
  input.rules.ranges = PaperRanges();
  if (rules.bias_range() != 0) {
    if (!std::isfinite(rules.bias_range()) || rules.bias_range() < 0) {
      return Status::InvalidArgument("evaluation " + std::to_string(item.evaluation_id()) + ": bias range " +
                                     std::to_string(rules.bias_range()) + " is not a positive number");
    }
    input.rules.ranges.bias = {-rules.bias_range(), rules.bias_range()};
  }
  const GenomeShape shape = GenomeShape::For(input.morphology, input.rules.layout);
  if (static_cast<std::size_t>(item.genome_size()) != shape.size()) {
    return Status::InvalidArgument("evaluation " + std::to_string(item.evaluation_id()) + ": genome has " +
                                   std::to_string(item.genome_size()) + " genes, expected " +
                                   std::to_string(shape.size()));
  }
  input.genome = Genome(shape, std::vector<double>(item.genome().begin(), item.genome().end()));
  if (!item.has_model()) {
    return Status::InvalidArgument("evaluation " + std::to_string(item.evaluation_id()) +
                                   ": no model parameters (a master of protocol 4 sends them with every item)");
  }
  auto model = ModelFromWire(item.model());
  if (!model.ok()) {
    return Status::InvalidArgument("evaluation " + std::to_string(item.evaluation_id()) + ": " + model.status().message());
  }
  input.model = model.value();
  input.target_distance = item.target_distance();
  input.steps = static_cast<int>(item.steps());
  input.seed = item.seed();
  return input;
}

wire::EvaluationRules RulesToWire(const EvaluationRules& rules) {
  wire::EvaluationRules out;
  out.set_layout(rules.layout == NeuronLayout::kCompact ? wire::LAYOUT_COMPACT : wire::LAYOUT_STANDARD);
  out.set_integrator(rules.integrator == Integrator::kForwardEuler ? wire::INTEGRATOR_EULER : wire::INTEGRATOR_RK4);
  out.set_touch(rules.touch == TouchRule::kAnyObject ? wire::TOUCH_ANY_OBJECT : wire::TOUCH_TARGET_ONLY);
  out.set_bias_range(rules.ranges.bias.hi);
  return out;
}

void ToWire(const EvaluationInput& input, std::uint64_t evaluation_id, std::uint64_t run_id,
            wire::EvaluationItem* item) {
  const wire::ModelParameters model = ModelToWire(input.model);
  ToWire(input.morphology, input.genome, input.target_distance, input.steps, input.seed, RulesToWire(input.rules),
         &model, evaluation_id, run_id, item);
}

wire::ModelParameters ModelToWire(const ModelParameters& m) {
  wire::ModelParameters out;
  out.set_back_sensor_x(m.back_sensor_x);
  out.set_claw_base_x(m.claw_base_x);
  out.set_claw_base_z(m.claw_base_z);
  out.set_arm_open_degrees(m.arm_open_degrees);
  out.set_claw_friction(m.claw_friction);
  out.set_claw_rolling_friction(m.claw_rolling_friction);
  out.set_ground_friction(m.ground_friction);
  out.set_servo_gain(m.servo_gain);
  out.set_strong_max_force(m.strong_max_force);
  out.set_claw_max_force(m.claw_max_force);
  out.set_still_linear_speed(m.still_linear_speed);
  out.set_still_angular_speed(m.still_angular_speed);
  out.set_still_target_change(m.still_target_change);
  out.set_still_window_steps(static_cast<std::uint32_t>(m.still_window_steps));
  out.set_fitness_form(m.fitness_form == FitnessForm::kEqn3 ? wire::FITNESS_EQN3 : wire::FITNESS_PER_STEP);
  return out;
}

Result<ModelParameters> ModelFromWire(const wire::ModelParameters& w) {
  ModelParameters m;
  m.back_sensor_x = w.back_sensor_x();
  m.claw_base_x = w.claw_base_x();
  m.claw_base_z = w.claw_base_z();
  m.arm_open_degrees = w.arm_open_degrees();
  m.claw_friction = w.claw_friction();
  m.claw_rolling_friction = w.claw_rolling_friction();
  m.ground_friction = w.ground_friction();
  m.servo_gain = w.servo_gain();
  m.strong_max_force = w.strong_max_force();
  m.claw_max_force = w.claw_max_force();
  m.still_linear_speed = w.still_linear_speed();
  m.still_angular_speed = w.still_angular_speed();
  m.still_target_change = w.still_target_change();
  m.still_window_steps = static_cast<int>(w.still_window_steps());
  m.fitness_form = w.fitness_form() == wire::FITNESS_EQN3 ? FitnessForm::kEqn3 : FitnessForm::kPerStep;
  for (double v : {m.back_sensor_x, m.claw_base_x, m.claw_base_z, m.arm_open_degrees, m.claw_friction,
                   m.claw_rolling_friction, m.ground_friction, m.servo_gain, m.strong_max_force, m.claw_max_force,
                   m.still_linear_speed, m.still_angular_speed, m.still_target_change}) {
    if (!std::isfinite(v)) return Status::InvalidArgument("a model parameter is not a finite number");
  }
  if (m.still_window_steps < 1 || m.servo_gain <= 0 || m.strong_max_force <= 0 || m.claw_max_force <= 0) {
    return Status::InvalidArgument("model parameters out of range (early-stop window, servo gain or forces not above 0)");
  }
  return m;
}

void ToWire(Morphology morphology, const Genome& genome, double target_distance, int steps, std::uint64_t seed,
            const wire::EvaluationRules& rules, const wire::ModelParameters* model, std::uint64_t evaluation_id,
            std::uint64_t run_id, wire::EvaluationItem* item) {
  item->set_evaluation_id(evaluation_id);
  item->set_run_id(run_id);
  item->set_morphology(morphology == Morphology::kQuadruped ? wire::QUADRUPED : wire::HEXAPOD);
  item->mutable_genome()->Assign(genome.genes().begin(), genome.genes().end());
  item->set_target_distance(target_distance);
  item->set_steps(static_cast<std::uint32_t>(steps));
  item->set_seed(seed);
  *item->mutable_rules() = rules;
  *item->mutable_model() = model != nullptr ? *model : ModelToWire(ModelParameters{});
}

void ToWire(const EvaluationResult& r, std::uint64_t evaluation_id, wire::EvaluationResult* out) {
  out->set_evaluation_id(evaluation_id);
  out->set_fitness(r.fitness);
  out->set_success(r.success);
  out->set_first_success_step(r.first_success_step);
  out->set_steps_simulated(static_cast<std::uint32_t>(r.steps_simulated));
  out->set_early_stopped(r.early_stopped);
  out->set_exploded(r.exploded);
  out->set_explosion(r.explosion);
  out->set_displacement(r.displacement);
  out->set_cpu_seconds(r.cpu_seconds);
  out->set_ode_messages(r.ode_messages);
}

EvaluationResult FromWire(const wire::EvaluationResult& in) {
  EvaluationResult r;
  r.fitness = in.fitness();
  r.success = in.success();
  r.first_success_step = in.first_success_step();
  r.steps_simulated = static_cast<int>(in.steps_simulated());
  r.early_stopped = in.early_stopped();
  r.exploded = in.exploded();
  r.explosion = in.explosion();
  r.displacement = in.displacement();
  r.cpu_seconds = in.cpu_seconds();
  r.ode_messages = in.ode_messages();
  return r;
}

}  // namespace chainlab
