#include "common/mutation.h"

namespace chainlab {

Mutation Mutate(const Genome& parent, const GeneRanges& ranges, double expected_replacements, Rng& rng) {
  const double probability = expected_replacements / static_cast<double>(parent.size());
  Mutation mutation{parent, {}};
  while (mutation.total() == 0) {
    for (std::size_t i = 0; i < parent.size(); ++i) {
      if (rng.Uniform01() >= probability) continue;
      const GeneGroup group = parent.shape().GroupOf(i);
      const GeneRange& r = ranges.of(group);
      mutation.child.genes()[i] = rng.Uniform(r.lo, r.hi);
      ++mutation.replacements[static_cast<int>(group)];
    }
  }
  return mutation;
}

}  // namespace chainlab
