// The null evaluator of `chainlab worker --null`: an instant, synthetic answer to an evaluation
// item, so that benchmarks measure the master rather than the physics. Never used in a real
// campaign (a master accepts null evaluators only with --allow-null).
#pragma once

#include "chainlab.pb.h"
#include "common/evaluation.h"

namespace chainlab {

// Fitness is a hash of the genome and distance in [0, 1), or above 1.825 for a success (one item in
// a thousand), steps as requested, no CPU time: a result that keeps the result rules.
EvaluationResult NullEvaluation(const wire::EvaluationItem& item);

}  // namespace chainlab
