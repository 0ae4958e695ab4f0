#include "worker/null_evaluator.h"

#include "common/fnv_hash.h"

namespace chainlab {

EvaluationResult NullEvaluation(const wire::EvaluationItem& item) {
  Fnv1a64 hash;
  hash.Add(item.genome().data(), sizeof(double) * static_cast<std::size_t>(item.genome_size()));
  const double d = item.target_distance();
  hash.Add(&d, sizeof d);
  const std::uint64_t h = hash.value();
  EvaluationResult r;
  const double u = static_cast<double>(h >> 11) * 0x1.0p-53;  // in [0, 1)
  r.success = (h & 1023) == 0;
  r.first_success_step = r.success ? 0 : -1;
  // The result rules hold (common/result_rules.h): a success scores above 1.825, nothing else does.
  r.fitness = r.success ? kSuccessFitness + (kFitnessMax - kSuccessFitness) * (0.5 + 0.5 * u) : u;

  r.steps_simulated = static_cast<int>(item.steps());
  return r;
}

}  // namespace chainlab
