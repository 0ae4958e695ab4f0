// What the master counts into a worker's WorkerCounts (store/records.h) between two records of them:
// the bookkeeping of results applied unconfirmed (docs/verification.md), which names the runs a
// worker found lying later may have moved.
#pragma once

#include <cstdint>

#include "store/records.h"

namespace chainlab {

// Counts one more result of run `run_id`, evaluation `ordinal`, applied without a confirmation:
// the run's count grows by one; its first ordinal is `ordinal` if it is the run's first such
// result, and its last ordinal becomes `ordinal`. REQUIRES: ordinals of a run counted in the order
// they were applied.
void AddUnconfirmed(WorkerCounts& counts, int run_id, std::int64_t ordinal);

}  // namespace chainlab
