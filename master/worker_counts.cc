#include "master/worker_counts.h"

namespace chainlab {

void AddUnconfirmed(WorkerCounts& counts, int run_id, std::int64_t ordinal) {
  WorkerCounts::Unconfirmed& u = counts.unconfirmed[run_id];
  if (u.results++ == 0) u.first_ordinal = ordinal;
  u.last_ordinal = ordinal;
}

}  // namespace chainlab
