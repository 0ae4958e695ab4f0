// Evaluation items for the tests of the wire and of what answers it (tests/proto, tests/worker): a
// quadruped's random genome and an item carrying it (or a cut or padded copy of it).
#pragma once

#include <cstdint>

#include "chainlab.pb.h"
#include "common/genome.h"
#include "common/rng.h"
#include "proto/evaluation_wire.h"

namespace chainlab::testing {

inline GenomeShape QuadrupedShape() { return GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kStandard); }

inline Genome RandomQuadruped(std::uint64_t seed, const GeneRanges& ranges = PaperRanges()) {
  Rng rng(seed);
  return RandomGenome(QuadrupedShape(), ranges, rng);
}

// Item 17 of run 3: `genes` genes taken (cyclically) from RandomQuadruped(1), d = 0.5 m, 100 steps,
// ODE seed 99, the default model's open choices.
inline wire::EvaluationItem QuadrupedItem(std::size_t genes) {
  wire::EvaluationItem item;
  item.set_evaluation_id(17);
  item.set_run_id(3);
  item.set_morphology(wire::QUADRUPED);
  const Genome genome = RandomQuadruped(1);
  for (std::size_t i = 0; i < genes; ++i) item.add_genome(genome.genes()[i % genome.size()]);
  item.set_target_distance(0.5);
  item.set_steps(100);
  item.set_seed(99);
  *item.mutable_model() = ModelToWire(ModelParameters{});
  return item;
}

}  // namespace chainlab::testing
