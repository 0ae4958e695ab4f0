// Every rule an evaluation result must satisfy, whoever computed it: the master checks each result
// a worker sends against them before it is applied (a result that breaks one is refused, and a
// worker that keeps breaking them is cut off: master/worker_conduct.h). They follow from the
// evaluation's own rules (common/evaluation.h, worker/fitness.h, worker/evaluate.cc):
//
//   fitness        finite, in [kFitnessMin, kFitnessMax]: a step scores D_left * D_right <= 1
//                  unless both tips touch, then 1 + D_back <= 2; the fitness is the maximum.
//   success        exactly when fitness > kSuccessFitness = 1.825. A success is a step with both
//                  tips touching and D_back > 0.825, which scores 1 + D_back > 1.825, so the
//                  fitness (the maximum) is above 1.825. Conversely a step scoring above 1.825
//                  cannot be a non-touching step (those score at most 1), so it had both tips
//                  touching and D_back > 0.825: a success. In floating point, x > 0.825 implies
//                  fl(1 + x) >= fl(1 + 0.825) (addition is monotone, it may round up to equality),
//                  so the rule checked is: success implies fitness >= kSuccessFitness, no success
//                  implies fitness <= kSuccessFitness; they differ from "fitness > 1.825" only at
//                  fitness == fl(1.825), allowed both ways. Under eqn 3 as printed (a variant's
//                  model.fitness_form = "eqn3") the maximum D_back may come from another step than
//                  the touch, so only "success implies fitness >= kSuccessFitness" holds.
//   first step     0 <= first_success_step < steps_simulated with a success (it is the 0-based
//                  step whose sensors scored it), -1 without.
//   steps          1 <= steps_simulated <= the steps asked for; exactly the steps asked for unless
//                  the evaluation stopped early or exploded; an explosion in the very first step
//                  (an ODE error before it completed) may leave 0.
//   early stop     only without a success or an explosion, after more than the model's
//                  still_window_steps steps (ModelParameters: a campaign variant's).
//   explosion      exploded: fitness 0, no success, not early-stopped, a description of what blew
//                  up; not exploded: no description.
//   the rest       cpu_seconds finite and >= 0, displacement finite, ode_messages >= 0.
// And two the master checks of the sender, not the numbers: a worker refuses no item (the master
// only makes valid ones, so a refusal is a broken worker), and sends results only for items leased
// to it (or leased to it before: a late answer).

#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "common/evaluation.h"

namespace chainlab {

enum class ResultRule {
  kFitnessRange,
  kSuccessThreshold,
  kFirstSuccessStep,
  kStepsSimulated,
  kEarlyStop,
  kExplosion,
  kMeasurements,
  kRefused,    // checked by the master: an honest worker refuses no item the master makes
  kNotLeased,  // checked by the master: a result only from a worker the item is leased to (the last)
};
inline constexpr int kResultRuleCount = static_cast<int>(ResultRule::kNotLeased) + 1;

// "fitness_range", "success_threshold", "first_success_step", "steps_simulated", "early_stop",
// "explosion", "measurements", "refused", "not_leased": the names the database records
// (worker_rejections.rule).

std::string_view ResultRuleName(ResultRule rule);

struct ResultViolation {
  ResultRule rule;
  std::string detail;  // the numbers, e.g. "first_success_step 150 with 100 steps simulated"
};

// The first rule `result` breaks for an evaluation asked for `steps_requested` steps of the model
// `model` (the run's variant's), or nullopt.
std::optional<ResultViolation> CheckResult(const EvaluationResult& result, int steps_requested,
                                           const ModelParameters& model = {});

}  // namespace chainlab
