#include "master/progress.h"

#include <cstdio>

#include "common/duration_text.h"

namespace chainlab {

std::string FormatProgressLine(const ProgressSnapshot& p) {
  const double rate = p.elapsed_seconds > 0 ? static_cast<double>(p.applied) / p.elapsed_seconds : 0;
  std::string eta = "?";
  if (!p.waiting.empty()) {
    eta = "- (waiting)";
  } else if (p.eta_seconds >= 0) {
    eta = FormatDuration(p.eta_seconds);
  }
  char line[320];
  std::snprintf(
      line, sizeof line,
      "[master] runs: %d active, %d done | %lld evaluations (%.1f/s) | %d workers, %d slots | budget %.1f%% | "
      "ETA %s",
      p.active_runs, p.done_runs, static_cast<long long>(p.applied), rate, p.workers, p.slots, 100 * p.budget_share,
      eta.c_str());
  std::string out = line;
  const std::int64_t settled = p.speculative_applied + p.speculative_wasted;
  if (settled > 0) {
    std::snprintf(line, sizeof line, " | speculation %d: %.0f%% useful", p.speculation_limit,
                  100.0 * static_cast<double>(p.speculative_applied) / static_cast<double>(settled));
    out += line;
  }
  if (p.confirmed > 0) {
    std::snprintf(line, sizeof line, " | confirmed by 2 machines: %lld", static_cast<long long>(p.confirmed));
    out += line;
  }
  if (p.self_confirmed > 0) {
    std::snprintf(line, sizeof line, " | self-confirmed (one machine): %lld", static_cast<long long>(p.self_confirmed));
    out += line;
  }
  if (p.cut_off > 0) {
    std::snprintf(line, sizeof line, " | %lld worker%s cut off (%lld disagreement%s)",
                  static_cast<long long>(p.cut_off), p.cut_off == 1 ? "" : "s", static_cast<long long>(p.disagreements),
                  p.disagreements == 1 ? "" : "s");
    out += line;
  }
  if (!p.waiting.empty()) out += " | WAITING: " + p.waiting;
  return out;
}

LogFields ProgressFields(const ProgressSnapshot& p) {
  const double rate = p.elapsed_seconds > 0 ? static_cast<double>(p.applied) / p.elapsed_seconds : 0;
  LogFields fields = {{"runs_active", std::int64_t{p.active_runs}},
                      {"runs_done", std::int64_t{p.done_runs}},
                      {"evaluations", p.applied},
                      {"evaluations_per_second", rate},
                      {"workers", std::int64_t{p.workers}},
                      {"slots", std::int64_t{p.slots}},
                      {"budget_share", p.budget_share}};
  if (p.eta_seconds >= 0 && p.waiting.empty()) fields.emplace_back("eta_seconds", p.eta_seconds);
  fields.insert(fields.end(), {{"speculation", std::int64_t{p.speculation_limit}},
                               {"speculative_applied", p.speculative_applied},
                               {"speculative_wasted", p.speculative_wasted},
                               {"cut_off", p.cut_off},
                               {"disagreements", p.disagreements},
                               {"confirmed", p.confirmed},
                               {"self_confirmed", p.self_confirmed}});
  if (!p.waiting.empty()) fields.emplace_back("waiting", p.waiting);
  return fields;
}

void LogProgress(const ProgressSnapshot& p) { LogInfoWithFields(FormatProgressLine(p), ProgressFields(p)); }

}  // namespace chainlab
