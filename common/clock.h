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

// Unix seconds as local time in strftime's `format`, e.g. "%H:%M:%S" -> "10:42:03" (for people: the
// progress line's and status's waits).
inline std::string LocalTime(double unix_seconds, const char* format) {
  const std::time_t t = static_cast<std::time_t>(unix_seconds);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buffer[64];
  std::strftime(buffer, sizeof buffer, format, &tm);
  return buffer;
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
