#include "common/run_seeds.h"

#include "common/rng.h"

namespace chainlab {

Genome InitialParent(std::uint64_t campaign_seed, std::uint64_t run_key, GenomeShape shape, const GeneRanges& ranges) {
  Rng rng(DeriveSeed(campaign_seed, run_key, 0, SeedPurpose::kRandomGenome));
  return RandomGenome(shape, ranges, rng);
}

Mutation ChildOfGeneration(std::uint64_t campaign_seed, std::uint64_t run_key, std::int64_t generation, const Genome& parent,
                           const GeneRanges& ranges, double expected_replacements) {
  Rng rng(DeriveSeed(campaign_seed, run_key, static_cast<std::uint64_t>(generation),
                     SeedPurpose::kMutation));
  return Mutate(parent, ranges, expected_replacements, rng);
}

std::uint64_t EvaluationSeed(std::uint64_t campaign_seed, std::uint64_t run_key, std::int64_t ordinal) {
  return DeriveSeed(campaign_seed, run_key, static_cast<std::uint64_t>(ordinal),
                    SeedPurpose::kEvaluation);
}

}  // namespace chainlab
