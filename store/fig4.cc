#include "dashboard/fig4.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace chainlab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kSecondsPerHour = 3600.0;

// A run's target distance once it had spent `limit` (steps or CPU seconds): the last harden at or
// under it, else the initial distance (the run_performance_* views).
double DistanceAt(const Fig4Run& run, bool steps, double limit) {
  double distance = run.initial_distance;
  for (const HardenPoint& h : run.hardens) {
    const double spent = steps ? static_cast<double>(h.steps_spent) : h.cpu_seconds_spent;
    if (spent <= limit) distance = h.distance_after;
  }
  return distance;
}

// The run's performance at each point before the end that it has reached.
std::vector<double> PointValues(const Fig4Run& run, const Fig4Input& in, bool hourly, int points) {
  std::vector<double> values;
  if (hourly) {
    // run_performance_hourly: hour 0, then each hour h with h * 3600 <= the run's CPU seconds.
    for (int h = 0; h < points; ++h) {
      if (h > 0 && h * kSecondsPerHour > run.cpu_seconds_spent) break;
      values.push_back(DistanceAt(run, false, h * kSecondsPerHour));
    }
    return values;
  }
  const double spent = in.steps_budget ? static_cast<double>(run.steps_spent) : run.cpu_seconds_spent;
  for (int k = 0; k < points; ++k) {
    const double limit = k * in.budget_per_run / kFig4Shares;
    if (limit <= spent + kFig4SpentTolerance) values.push_back(DistanceAt(run, in.steps_budget, limit));
  }
  return values;
}

Fig4Cell MeanSe(const std::vector<double>& values) {
  Fig4Cell cell;
  cell.n = static_cast<int>(values.size());
  if (values.empty()) {
    cell.mean = cell.se = kNaN;
    return cell;
  }
  double sum = 0;
  for (double v : values) sum += v;
  cell.mean = sum / cell.n;
  if (cell.n < 2) {
    cell.se = kNaN;
    return cell;
  }
  double squares = 0;
  for (double v : values) squares += (v - cell.mean) * (v - cell.mean);
  cell.se = std::sqrt(squares / (cell.n - 1) / cell.n);
  return cell;
}

}  // namespace

int Fig4BestCount(int n) {
  if (n <= 0) return 0;
  return std::max(1, static_cast<int>(std::floor(kFig4BestFraction * n + 0.5)));
}

Fig4 ComputeFig4(const Fig4Input& in) {
  Fig4 fig;
  // The points before the end, and their labels.
  fig.hourly = !in.steps_budget && in.budget_per_run >= kFig4MinHourlyBudget;
  int points = kFig4Shares;
  if (fig.hourly) {
    points = static_cast<int>(std::ceil(in.budget_per_run / kSecondsPerHour));
    fig.labels.push_back("start");
    for (int h = 1; h < points; ++h) fig.labels.push_back(std::to_string(h) + " h");
    fig.x_label = "CPU hours";
  } else {
    for (int k = 0; k < points; ++k) fig.labels.push_back(std::to_string(k) + "/" + std::to_string(kFig4Shares));
    fig.x_label = in.steps_budget ? "share of the run's budget (simulated steps)"
                                  : "share of the run's budget (CPU seconds, under 2 hours)";
  }
  fig.labels.push_back("end");

  // Per regime and trial: the best runs, then mean ± SE at each point.
  fig.regimes.resize(std::max(0, in.regimes));
  for (int g = 0; g < in.regimes; ++g) {
    for (int t = 0; t < in.trials; ++t) {
      std::vector<const Fig4Run*> group;
      for (const Fig4Run& r : in.runs) {
        if (r.regime == g && r.trial == t) group.push_back(&r);
      }
      std::sort(group.begin(), group.end(), [](const Fig4Run* a, const Fig4Run* b) {
        if (a->target_distance != b->target_distance) return a->target_distance > b->target_distance;
        return a->run_id < b->run_id;
      });
      group.resize(Fig4BestCount(static_cast<int>(group.size())));
      Fig4Trial trial;
      trial.trial = t;
      trial.runs = 0;
      for (const Fig4Run& r : in.runs) trial.runs += r.regime == g && r.trial == t;
      std::vector<std::vector<double>> per_run;
      for (const Fig4Run* r : group) {
        trial.best_runs.push_back(r->run_id);
        per_run.push_back(PointValues(*r, in, fig.hourly, points));
      }
      for (int k = 0; k < points; ++k) {
        std::vector<double> values;
        for (const std::vector<double>& v : per_run) {
          if (k < static_cast<int>(v.size())) values.push_back(v[k]);
        }
        trial.cells.push_back(MeanSe(values));
      }
      std::vector<double> finals;
      int not_done = 0;
      for (const Fig4Run* r : group) {
        finals.push_back(r->target_distance);
        not_done += !r->done;
      }
      Fig4Cell end = MeanSe(finals);
      end.not_done = not_done;
      trial.cells.push_back(end);
      fig.regimes[g].push_back(std::move(trial));
    }
  }
  return fig;
}

}  // namespace chainlab
