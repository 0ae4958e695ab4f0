// The explicit random generator. There is no global random state anywhere in chainlab: every
// function that draws takes an Rng&.
//
// Seeding: a run's generator for a generation is seeded from (campaign seed, run index, generation,
// purpose) by DeriveSeed, a SplitMix64 chain, so that any generation's draws can be reproduced
// without replaying the ones before it. The engine is std::mt19937_64, whose output sequence the
// C++ standard fixes; doubles are made from its 64-bit output by our own conversion (the standard
// library's distributions are implementation-defined, so they are never used).
#pragma once

#include <cstdint>
#include <random>

namespace chainlab {

// What a derived seed is used for, so that independent streams of one generation never overlap.
enum class SeedPurpose : std::uint64_t {
  kRandomGenome = 1,  // the run's initial random parent
  kMutation = 2,      // the child of a generation
  kEvaluation = 3,    // ODE's own generator (dRandSetSeed) for an evaluation
  kSpotCheck = 4,     // the master's choice of the results it confirms at random (verify_sample)
};

// One step of SplitMix64 (Steele, Lea, Flood 2014): a bijective 64-bit mix.
std::uint64_t SplitMix64(std::uint64_t x);

// The seed for (campaign seed, run, generation, purpose): SplitMix64 applied to each part in turn.
std::uint64_t DeriveSeed(std::uint64_t campaign_seed, std::uint64_t run, std::uint64_t generation, SeedPurpose purpose);

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1): the top 53 bits of one 64-bit draw, times 2^-53.
  // (Inline: the hill climber draws one per gene of every child, and a call each was a fifth of
  // the master's time.)
  double Uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi). REQUIRES: lo <= hi. Returns lo + (hi - lo) * Uniform01().
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  // A raw 64-bit draw.
  std::uint64_t Next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace chainlab
