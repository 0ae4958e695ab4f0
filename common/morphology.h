// The two robots of the paper and the two neuron layouts of the rulings, and what follows from
// them for the controller: how many legs, motors and motor neurons. One source of truth for these
// counts: the genome size and the body plan are both derived from here.
#pragma once

#include <string>
#include <string_view>

#include "common/status.h"

namespace chainlab {

enum class Morphology { kQuadruped, kHexapod };  // regime I, regime II

// kStandard: one neuron per leg motor, one for the claw base, one shared by both claw arms and one
// shared by both claw tips (11 / 15 neurons; the paper's text and the original code).
// kCompact: a single "grip" neuron drives arms and tips (10 / 14 neurons; the paper's printed
// parameter counts 180 / 308). Configurable ruling; kStandard is the default.
enum class NeuronLayout { kStandard, kCompact };

inline constexpr int kSensorCount = 6;     // 2 touch, 3 distance, 1 rotation
inline constexpr int kClawMotorCount = 5;  // claw base, 2 claw arms, 2 claw tips
inline constexpr int kMotorsPerLeg = 2;    // hip (body-upper leg), knee (upper-lower leg)

// Number of legs: 4 for the quadruped, 6 for the hexapod.
constexpr int LegCount(Morphology m) { return m == Morphology::kQuadruped ? 4 : 6; }
// Number of motors: 13 for the quadruped, 17 for the hexapod.
constexpr int MotorCount(Morphology m) { return LegCount(m) * kMotorsPerLeg + kClawMotorCount; }
// Number of motor neurons: legs*2 + claw base + (arms, tips) or (grip).
constexpr int NeuronCount(Morphology m, NeuronLayout layout) {
  return LegCount(m) * kMotorsPerLeg + 1 + (layout == NeuronLayout::kStandard ? 2 : 1);
}

// "quadruped" / "hexapod"; "standard" / "compact".
std::string_view MorphologyName(Morphology m);
std::string_view NeuronLayoutName(NeuronLayout layout);
// Parses a name as printed by MorphologyName / NeuronLayoutName; an error names the bad input.
Result<Morphology> ParseMorphology(std::string_view name);
Result<NeuronLayout> ParseNeuronLayout(std::string_view name);

}  // namespace chainlab
