#include "worker/numerics_fingerprint.h"

#include "common/fnv_hash.h"
#include "common/genome.h"
#include "common/rng.h"
#include "worker/evaluate.h"

namespace chainlab {
namespace {

template <typename T>
void AddValue(Fnv1a64& hash, const T& value) {
  hash.Add(&value, sizeof value);
}

Status AddReference(Morphology morphology, Fnv1a64& hash) {
  const EvaluationInput input = NumericsReferenceInput(morphology);
  Trace trace;
  SimulationOptions options;
  options.trace = &trace;
  auto result = Evaluate(input, options);
  if (!result.ok()) return result.status();
  for (const Trace::Row& row : trace.rows) {
    for (double sensor : row.sensors) AddValue(hash, sensor);
    for (const BodyPose& pose : row.poses) {
      for (double x : pose.position) AddValue(hash, x);
      for (double q : pose.quaternion) AddValue(hash, q);
    }
  }
  const EvaluationResult& r = result.value();
  AddValue(hash, r.fitness);
  AddValue(hash, r.displacement);
  AddValue(hash, r.steps_simulated);
  AddValue(hash, r.first_success_step);
  return Status::Ok();
}

}  // namespace

EvaluationInput NumericsReferenceInput(Morphology morphology) {
  EvaluationInput input;
  input.morphology = morphology;
  Rng rng(kNumericsReferenceSeed);
  input.genome = RandomGenome(GenomeShape::For(morphology, input.rules.layout), input.rules.ranges, rng);
  input.target_distance = 0.0;
  input.steps = kNumericsReferenceSteps;
  input.seed = kNumericsReferenceSeed;
  return input;
}

Result<std::string> NumericsFingerprint() {
  Fnv1a64 hash;
  for (Morphology morphology : {Morphology::kQuadruped, Morphology::kHexapod}) {
    if (Status s = AddReference(morphology, hash); !s.ok()) return s;
  }
  return hash.Hex();
}

}  // namespace chainlab
