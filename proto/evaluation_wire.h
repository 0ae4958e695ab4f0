// Conversions between the wire protocol's evaluation messages (proto/chainlab.proto) and the
// evaluation types master and worker share (common/evaluation.h), with the checks a worker applies
// to what it receives.
#pragma once

#include "chainlab.pb.h"
#include "common/evaluation.h"
#include "common/status.h"

namespace chainlab {

// An evaluation item as the evaluation function's input. Errors name the problem (unknown
// morphology, a genome of the wrong size); gene ranges are checked by Evaluate() itself.
Result<EvaluationInput> FromWire(const wire::EvaluationItem& item);
// The wire form of an input; the inverse of FromWire.
void ToWire(const EvaluationInput& input, std::uint64_t evaluation_id, std::uint64_t run_id,
            wire::EvaluationItem* item);
// The same from its parts, with the rules and the model already in wire form (the master's hot path:
// the genome is copied only into the message). `model` may be null: the default open choices.
void ToWire(Morphology morphology, const Genome& genome, double target_distance, int steps, std::uint64_t seed,
            const wire::EvaluationRules& rules, const wire::ModelParameters* model, std::uint64_t evaluation_id,
            std::uint64_t run_id, wire::EvaluationItem* item);

void ToWire(const EvaluationResult& result, std::uint64_t evaluation_id, wire::EvaluationResult* out);
EvaluationResult FromWire(const wire::EvaluationResult& result);

wire::EvaluationRules RulesToWire(const EvaluationRules& rules);
wire::ModelParameters ModelToWire(const ModelParameters& model);
// The open choices an item carries; an error naming what is wrong (none given, a value that is not
// finite, an early-stop window of 0).
Result<ModelParameters> ModelFromWire(const wire::ModelParameters& model);

}  // namespace chainlab
