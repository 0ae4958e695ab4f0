#include "store/progress_rate.h"

namespace chainlab {

std::optional<ProgressRate> RateOf(const CampaignSnapshot& s) {
  if (!s.last_progress || !s.window_progress || s.last_progress->at <= s.window_progress->at) return std::nullopt;
  const ProgressPoint& first = *s.window_progress;
  const ProgressPoint& last = *s.last_progress;
  ProgressRate r;
  r.window_seconds = last.at - first.at;
  r.as_of = last.at;
  r.evaluations_per_second = static_cast<double>(last.evaluations - first.evaluations) / r.window_seconds;
  r.budget_per_second = s.layout->config.budget_unit == BudgetUnit::kSteps
                            ? static_cast<double>(last.steps_spent - first.steps_spent) / r.window_seconds
                            : (last.cpu_seconds_spent - first.cpu_seconds_spent) / r.window_seconds;
  return r;
}

bool MasterRunning(const CampaignSnapshot& s, double now) {
  return s.last_progress && now - s.last_progress->at <= kMasterIdleSeconds;
}

}  // namespace chainlab
