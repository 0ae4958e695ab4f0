// Mutation of the hill climber (the paper's Fig. 2 line 4, as the rulings read it): a child is a
// copy of its parent in which each gene is replaced, with probability expected/P, by a fresh
// uniform value from its group's range; a pass that replaces nothing is repeated until one does.
#pragma once

#include <array>

#include "common/genome.h"
#include "common/rng.h"

namespace chainlab {

// The paper's expected number of replacements per child (the original code used 1: configurable).
inline constexpr double kPaperExpectedReplacements = 10.0;

struct Mutation {
  Genome child;
  // Replacements in the pass that produced the child, per GeneGroup (indexed by its value).
  std::array<int, kGeneGroupCount> replacements{};
  int total() const { return replacements[0] + replacements[1] + replacements[2] + replacements[3]; }
};

// The child of `parent`. REQUIRES: 0 < expected_replacements <= parent.size().
// The draws, in order: for each pass, one Uniform01 per gene, and one Uniform(lo, hi) after each
// draw that selects the gene.
Mutation Mutate(const Genome& parent, const GeneRanges& ranges, double expected_replacements, Rng& rng);

}  // namespace chainlab
