// The numerics fingerprint: a hash of what this process's arithmetic gives for a fixed reference
// controller, so that a machine whose CPU, libm or build computes other bits is refused at a
// campaign's door instead of disagreeing with the others later (README, "Determinism";
// docs/protocol.md, Hello). The model fingerprint (model_description.h) says which world is
// simulated; this one says whether it is simulated to the same bits.
//
// What it hashes: for each morphology (quadruped, then hexapod), the evaluation of a fixed random
// controller (kNumericsReferenceSeed) at d = 0 for kNumericsReferenceSteps steps: at every step the six
// sensor values and every body's position and quaternion, then the result's fitness, displacement,
// steps simulated and first success step. Not the trace file, whose columns may grow.
#pragma once

#include <cstdint>
#include <string>

#include "common/evaluation.h"
#include "common/morphology.h"
#include "common/status.h"

namespace chainlab {

inline constexpr int kNumericsReferenceSteps = 400;
inline constexpr std::uint64_t kNumericsReferenceSeed = 20081217;

// The reference evaluation of `morphology`: a random controller of kNumericsReferenceSeed at d = 0 for
// kNumericsReferenceSteps steps, the default rules.
EvaluationInput NumericsReferenceInput(Morphology morphology);

// 16 hex digits (FNV-1a 64). Takes about 2 x 400 steps of simulation (tens of milliseconds).
// Fails only if ODE cannot be used (the error says why).
Result<std::string> NumericsFingerprint();

}  // namespace chainlab
