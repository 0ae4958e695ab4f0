#include "store/fig4.h"

#include <algorithm>
#include <limits>

#include "store/fig4_sql.h"

namespace chainlab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double RealOrNaN(const Statement& q, std::string_view column) { return q.IsNull(column) ? kNaN : q.Real(column); }

}  // namespace

Result<Fig4> ReadFig4(Database& db, int regimes, int trials, std::optional<int> variant) {
  if (Status s = db.Exec(kFig4Sql); !s.ok()) return Status::Internal("creating Fig. 4's views: " + s.message());
  if (variant) {  // the figure of one variant's runs: fig4.sql's views read fig4_runs
    const std::string only =
        "DROP VIEW temp.fig4_runs; CREATE TEMP VIEW fig4_runs AS SELECT * FROM runs WHERE variant = " +
        std::to_string(*variant);
    if (Status s = db.Exec(only); !s.ok()) {
      return Status::Internal("restricting Fig. 4 to variant " + std::to_string(*variant) + ": " + s.message());
    }
  }
  {
    // A harden must belong to one of the runs.
    Statement q = db.Prepare(
        "SELECT run_id FROM scaffold_events WHERE kind = 'harden' AND run_id NOT IN (SELECT run_id FROM runs) "
        "LIMIT 1");
    if (!q.ok()) return q.error();
    if (q.Step()) {
      return Status::InvalidArgument("scaffold event of run " + std::to_string(q.Int("run_id")) +
                                     ", which the runs table lacks");
    }
    if (!q.error().ok()) return q.error();
  }
  Fig4 fig;
  std::string budget_unit;
  {
    Statement q = db.Prepare("SELECT best_fraction, hourly, budget_unit FROM fig4_layout");
    if (!q.ok() || !q.Step()) return db.LastError("reading fig4_layout");
    fig.best_fraction = q.Real("best_fraction");
    fig.hourly = q.Int("hourly") != 0;
    budget_unit = q.Text("budget_unit");
    if (!q.error().ok()) return q.error();
  }
  {
    Statement q = db.Prepare("SELECT label FROM fig4_points ORDER BY point");
    if (!q.ok()) return q.error();
    while (q.Step()) fig.labels.push_back(q.Text("label"));
    if (!q.error().ok()) return q.error();
  }
  fig.x_label = fig.hourly               ? "CPU hours"
                : budget_unit == "steps" ? "share of the run's budget (simulated steps)"
                                         : "share of the run's budget (CPU seconds, under 2 hours)";

  // Every group of the config, empty until the views fill it.
  fig.regimes.resize(std::max(0, regimes));
  for (auto& groups : fig.regimes) {
    for (int t = 0; t < trials; ++t) {
      Fig4Trial trial;
      trial.trial = t;
      trial.variant = variant.value_or(0);
      trial.cells.assign(fig.labels.size(), Fig4Cell{kNaN, kNaN, 0, 0});
      groups.push_back(std::move(trial));
    }
  }
  auto group = [&](std::int64_t regime, std::int64_t trial) -> Fig4Trial* {
    if (regime < 0 || regime >= regimes || trial < 0 || trial >= trials) return nullptr;
    return &fig.regimes[regime][trial];
  };
  {
    Statement q = db.Prepare("SELECT regime, trial, run_id FROM fig4_best_runs ORDER BY regime, trial, rank");
    if (!q.ok()) return q.error();
    while (q.Step()) {
      Fig4Trial* t = group(q.Int("regime"), q.Int("trial"));
      if (t) t->best_runs.push_back(static_cast<int>(q.Int("run_id")));
    }
    if (!q.error().ok()) return q.error();
  }
  Statement q = db.Prepare("SELECT regime, trial, point, runs, n, mean, se, not_done FROM fig4_cells");
  if (!q.ok()) return q.error();
  while (q.Step()) {
    Fig4Trial* t = group(q.Int("regime"), q.Int("trial"));
    if (!t) continue;  // a group the config does not have: not part of the figure
    const std::int64_t point = q.Int("point");
    if (point < 0 || point >= static_cast<std::int64_t>(fig.labels.size())) {
      return Status::Internal("fig4_cells: a point outside fig4_points");
    }
    t->runs = static_cast<int>(q.Int("runs"));
    t->cells[point] = Fig4Cell{RealOrNaN(q, "mean"), RealOrNaN(q, "se"), static_cast<int>(q.Int("n")),
                               static_cast<int>(q.Int("not_done"))};
  }
  if (!q.error().ok()) return q.error();
  return fig;
}

}  // namespace chainlab
