// Where a run's randomness comes from: one place for the seed derivation that the hill climber
// (campaign/hill_climber.cc), the store's lineage rebuild (store/store_queries.cc) and replay
// (store/replay.cc) must agree on bit for bit. Run r of a campaign with seed S draws
//   its initial parent from  DeriveSeed(S, r, 0, kRandomGenome),
//   the child of generation g (1-based: the g-th child) from DeriveSeed(S, r, g, kMutation),
//   ODE's seed of its n-th evaluation (0-based, any kind) from DeriveSeed(S, r, n, kEvaluation).
// Nothing else in a run is random (docs/config.md, "Seeding").
#pragma once

#include <cstdint>

#include "common/genome.h"
#include "common/mutation.h"

namespace chainlab {

// The initial random parent of run `run_id`.
Genome InitialParent(std::uint64_t campaign_seed, int run_id, GenomeShape shape, const GeneRanges& ranges);

// The child of generation `generation` (>= 1) of run `run_id`, made from `parent`.
// REQUIRES: 0 < expected_replacements <= parent.size().
Mutation ChildOfGeneration(std::uint64_t campaign_seed, int run_id, std::int64_t generation, const Genome& parent,
                           const GeneRanges& ranges, double expected_replacements);

// ODE's seed for the run's evaluation number `ordinal` (0-based).
std::uint64_t EvaluationSeed(std::uint64_t campaign_seed, int run_id, std::int64_t ordinal);

}  // namespace chainlab
