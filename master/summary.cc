#include "master/summary.h"

#include <cstdio>

namespace chainlab {

Result<std::string> FormatSummary(Store& store) {
  auto campaign = store.ReadCampaign();
  if (!campaign.ok()) return campaign.status();
  Statement q = store.db().Prepare(
      "SELECT regime, morphology, trial, initial_distance, count(*), sum(status = 'done'), max(target_distance), "
      "avg(target_distance), sum(successes), sum(evaluations), sum(steps_spent), sum(cpu_seconds_spent) "
      "FROM run_state GROUP BY regime, trial ORDER BY regime, trial");
  if (!q.ok()) return q.error();
  std::string out = "campaign '" + campaign.value().name + "' (seed " + std::to_string(campaign.value().seed) +
                    ", created " + campaign.value().created_at + ")\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-7s %-9s %-5s %6s %5s %5s %9s %9s %9s %11s %9s\n", "regime", "robot", "trial",
                "d0(m)", "runs", "done", "best d", "mean d", "successes", "evaluations", "cpu h");
  out += line;
  static const char* roman[] = {"I", "II", "III", "IV", "V", "VI"};
  std::int64_t runs = 0, done = 0, evaluations = 0;
  while (q.Step()) {
    const int regime = static_cast<int>(q.Int(0));
    std::snprintf(line, sizeof line, "%-7s %-9s %-5lld %6.2f %5lld %5lld %9.2f %9.3f %9lld %11lld %9.3f\n",
                  regime < 6 ? roman[regime] : "?", q.Text(1).c_str(), static_cast<long long>(q.Int(2) + 1), q.Real(3),
                  static_cast<long long>(q.Int(4)), static_cast<long long>(q.Int(5)), q.Real(6), q.Real(7),
                  static_cast<long long>(q.Int(8)), static_cast<long long>(q.Int(9)), q.Real(11) / 3600.0);
    out += line;
    runs += q.Int(4);
    done += q.Int(5);
    evaluations += q.Int(9);
  }
  if (!q.error().ok()) return q.error();
  std::snprintf(line, sizeof line, "%lld of %lld runs done, %lld evaluations\n", static_cast<long long>(done),
                static_cast<long long>(runs), static_cast<long long>(evaluations));
  out += line;
  return out;
}

}  // namespace chainlab
