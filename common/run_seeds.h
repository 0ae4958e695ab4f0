// Where a run's randomness comes from: one place for the seed derivation that the hill climber
// (campaign/hill_climber.cc), the store's lineage rebuild (store/store_queries.cc) and replay
// (store/replay.cc) must agree on bit for bit. A run is named by its key k = RunSeedKey(regime,
// trial, index), which does not depend on how many regimes, trials or runs per trial the campaign
// has (so a campaign grown by more runs keeps every run's draws). Run k of a campaign with seed S draws
//   its initial parent from  DeriveSeed(S, k, 0, kRandomGenome),
//   the child of generation g (1-based: the g-th child) from DeriveSeed(S, k, g, kMutation),
//   ODE's seed of its n-th evaluation (0-based, any kind) from DeriveSeed(S, k, n, kEvaluation).
// Nothing else in a run is random (docs/config.md, "Seeding").
#pragma once

#include <cstdint>

#include "common/genome.h"
#include "common/mutation.h"

namespace chainlab {

// The key of the `index`-th run (0-based) of trial `trial` of regime `regime` (both 0-based):
// regime in bits 48..63, trial in bits 24..47, index in bits 0..23.
// REQUIRES: 0 <= regime < 2^16, 0 <= trial < 2^24, 0 <= index < 2^24.
constexpr std::uint64_t RunSeedKey(int regime, int trial, int index) {
  return (static_cast<std::uint64_t>(regime) << 48) | (static_cast<std::uint64_t>(trial) << 24) |
         static_cast<std::uint64_t>(index);
}

// The initial random parent of the run with key `run_key`.
Genome InitialParent(std::uint64_t campaign_seed, std::uint64_t run_key, GenomeShape shape, const GeneRanges& ranges);

// The child of generation `generation` (>= 1) of the run with key `run_key`, made from `parent`.
// REQUIRES: 0 < expected_replacements <= parent.size().
Mutation ChildOfGeneration(std::uint64_t campaign_seed, std::uint64_t run_key, std::int64_t generation,
                           const Genome& parent, const GeneRanges& ranges, double expected_replacements);

// ODE's seed for the evaluation number `ordinal` (0-based) of the run with key `run_key`.
std::uint64_t EvaluationSeed(std::uint64_t campaign_seed, std::uint64_t run_key, std::int64_t ordinal);

}  // namespace chainlab
