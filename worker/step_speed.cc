#include "worker/step_speed.h"

#include "common/genome.h"
#include "worker/evaluate.h"
#include "worker/ode_runtime.h"

namespace chainlab {

Result<StepSpeed> MeasureStepSpeed(Morphology morphology, const EvaluationRules& rules, const ModelParameters& model,
                                   int evaluation_steps, double cpu_seconds, Rng& rng) {
  if (Status ode = InitOde(); !ode.ok()) return ode;
  StepSpeed speed;
  while (speed.evaluations == 0 || speed.cpu_seconds < cpu_seconds) {
    EvaluationInput input;
    input.morphology = morphology;
    input.genome = RandomGenome(GenomeShape::For(morphology, rules.layout), rules.ranges, rng);
    input.steps = evaluation_steps;
    input.seed = static_cast<std::uint64_t>(speed.evaluations);
    input.rules = rules;
    input.model = model;
    auto result = Evaluate(input);
    if (!result.ok()) return result.status();
    ++speed.evaluations;
    speed.steps += result.value().steps_simulated;
    speed.cpu_seconds += result.value().cpu_seconds;
  }
  speed.us_per_step = speed.steps > 0 ? 1e6 * speed.cpu_seconds / static_cast<double>(speed.steps) : 0;
  return speed;
}

}  // namespace chainlab
