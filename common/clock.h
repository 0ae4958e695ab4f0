// Wall-clock time as the campaign database records it (docs/schema.md: workers.last_seen,
// master_progress.at, runs.updated_at): seconds since the Unix epoch, as a double.
#pragma once

#include <chrono>
#include <ctime>
#include <string>

namespace chainlab {

// Now, in seconds since the Unix epoch (system clock: may jump; use steady_clock for durations).
inline double UnixSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Now as UTC ISO 8601 to the second, e.g. "2026-12-17T10:41:05Z" (campaign.created_at, campaign_changes.at).
inline std::string IsoUtcNow() {
  char buffer[32];
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

}  // namespace chainlab
