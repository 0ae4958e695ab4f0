// Wall-clock time as the campaign database records it (docs/schema.md: workers.last_seen,
// master_progress.at, runs.updated_at): seconds since the Unix epoch, as a double.
#pragma once

#include <chrono>

namespace chainlab {

// Now, in seconds since the Unix epoch (system clock: may jump; use steady_clock for durations).
inline double UnixSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace chainlab
