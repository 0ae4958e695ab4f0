#include "common/result_rules.h"

#include <cmath>

namespace chainlab {
namespace {

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

ResultViolation Broken(ResultRule rule, std::string detail) { return {rule, std::move(detail)}; }

}  // namespace

std::string_view ResultRuleName(ResultRule rule) {
  switch (rule) {
    case ResultRule::kFitnessRange: return "fitness_range";
    case ResultRule::kSuccessThreshold: return "success_threshold";
    case ResultRule::kFirstSuccessStep: return "first_success_step";
    case ResultRule::kStepsSimulated: return "steps_simulated";
    case ResultRule::kEarlyStop: return "early_stop";
    case ResultRule::kExplosion: return "explosion";
    case ResultRule::kMeasurements: return "measurements";
    case ResultRule::kRefused: return "refused";
    case ResultRule::kNotLeased: return "not_leased";
  }
  return "?";
}

std::optional<ResultViolation> CheckResult(const EvaluationResult& r, int steps_requested,
                                           const ModelParameters& model) {
  const std::string steps = std::to_string(r.steps_simulated);
  if (!std::isfinite(r.fitness) || r.fitness < kFitnessMin || r.fitness > kFitnessMax) {
    return Broken(ResultRule::kFitnessRange, "fitness " + Number(r.fitness) + " outside [0, 2]");
  }
  if (r.success && r.fitness < kSuccessFitness) {
    return Broken(ResultRule::kSuccessThreshold,
                  "a success with fitness " + Number(r.fitness) + " (a success scores above 1.825)");
  }
  if (!r.success && r.fitness > kSuccessFitness && model.fitness_form == FitnessForm::kPerStep) {
    return Broken(ResultRule::kSuccessThreshold, "fitness " + Number(r.fitness) + " above 1.825 without a success");
  }
  const int floor = r.exploded ? 0 : 1;
  if (r.steps_simulated < floor || r.steps_simulated > steps_requested) {
    return Broken(ResultRule::kStepsSimulated, "steps_simulated " + steps + " outside [" + std::to_string(floor) +
                                                   ", " + std::to_string(steps_requested) + "]");
  }
  if (!r.early_stopped && !r.exploded && r.steps_simulated != steps_requested) {
    return Broken(ResultRule::kStepsSimulated, "steps_simulated " + steps + " of " + std::to_string(steps_requested) +
                                                   " without an early stop or an explosion");
  }
  if (r.success && (r.first_success_step < 0 || r.first_success_step >= r.steps_simulated)) {
    return Broken(ResultRule::kFirstSuccessStep,
                  "first_success_step " + std::to_string(r.first_success_step) + " with " + steps + " steps simulated");
  }
  if (!r.success && r.first_success_step != -1) {
    return Broken(ResultRule::kFirstSuccessStep,
                  "first_success_step " + std::to_string(r.first_success_step) + " without a success (must be -1)");
  }
  if (r.early_stopped && (r.success || r.exploded || r.steps_simulated <= model.still_window_steps)) {
    return Broken(ResultRule::kEarlyStop, "early stop after " + steps + " steps" +
                                              (r.success ? " with a success" : "") +
                                              (r.exploded ? " and an explosion" : "") + " (it needs more than " +
                                              std::to_string(model.still_window_steps) + " still steps, no success)");
  }
  if (r.exploded && (r.fitness != 0 || r.success || r.explosion.empty())) {
    return Broken(ResultRule::kExplosion, "an explosion with fitness " + Number(r.fitness) +
                                              (r.success ? ", a success" : "") +
                                              (r.explosion.empty() ? ", no description" : ""));
  }
  if (!r.exploded && !r.explosion.empty()) {
    return Broken(ResultRule::kExplosion,
                  "an explosion description ('" + r.explosion.substr(0, 80) + "') without an explosion");
  }
  if (!std::isfinite(r.cpu_seconds) || r.cpu_seconds < 0) {
    return Broken(ResultRule::kMeasurements, "cpu_seconds " + Number(r.cpu_seconds) + " (must be finite, >= 0)");
  }
  if (!std::isfinite(r.displacement)) return Broken(ResultRule::kMeasurements, "displacement is not finite");
  if (r.ode_messages < 0) return Broken(ResultRule::kMeasurements, "ode_messages " + std::to_string(r.ode_messages));
  return std::nullopt;
}

}  // namespace chainlab
