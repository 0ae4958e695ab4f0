// This machine's CPU time per simulated step (`chainlab cost`): random genomes evaluated one after
// another in this thread, as bench/evaluation_bench's BM_Evaluate rows do. A random genome mostly
// stands or stumbles; an evolved one that walks and grips makes more contacts, and may cost more
// per step.
#pragma once

#include "common/evaluation.h"
#include "common/model_parameters.h"
#include "common/morphology.h"
#include "common/rng.h"
#include "common/status.h"

namespace chainlab {

struct StepSpeed {
  long evaluations = 0;
  long steps = 0;            // simulated (an early-stopped evaluation simulates fewer than asked)
  double cpu_seconds = 0;    // this thread's, summed over the evaluations
  double us_per_step = 0;    // 1e6 x cpu_seconds / steps
};

// Evaluates random genomes of `morphology` (drawn from `rng`, within rules.ranges) for
// `evaluation_steps` steps each at d = 0 with `model`, until `cpu_seconds` of this thread's CPU time
// are spent (at least one evaluation). Error: ODE unusable, or an evaluation failed (its message).
// REQUIRES: cpu_seconds > 0, evaluation_steps >= 1.
Result<StepSpeed> MeasureStepSpeed(Morphology morphology, const EvaluationRules& rules, const ModelParameters& model,
                                   int evaluation_steps, double cpu_seconds, Rng& rng);

}  // namespace chainlab
