// The paper's Fig. 4 as `chainlab report` tabulates it (analysis/report.py fig4_section, with
// analysis/campaign_stats.py and the run_performance_* views of docs/schema.md), computed here from
// plain values so that the dashboard can show it while a campaign runs. The same numbers as the
// report's `fig4-regime-G` tables for the same database: tests/dashboard/test_dashboard_api.py
// compares the two.
//
// Per regime and trial: the best 30 % of the runs by their current target distance (rounded half
// up, at least one; ties by run id), and their performance (target distance) at each budget point:
// the start and each CPU hour before the budget's end (a CPU budget of 2 h or more), or each 18th of
// the budget before its end (otherwise), then the end (each run's current target distance). A run
// counts at a point only once it has spent that much.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace chainlab {

inline constexpr double kFig4BestFraction = 0.3;        // the paper's 30 of 100
inline constexpr int kFig4Shares = 18;                  // the paper's 18 hours, as 18ths of a budget
inline constexpr double kFig4MinHourlyBudget = 7200.0;  // CPU s: shorter CPU budgets go in 18ths
inline constexpr double kFig4SpentTolerance = 1e-9;     // a run "reached" k/18 of its budget

// A harden: the target distance a run moved to, and what it had spent then.
struct HardenPoint {
  double distance_after = 0;  // m
  std::int64_t steps_spent = 0;
  double cpu_seconds_spent = 0;
};

struct Fig4Run {
  int run_id = 0;
  int regime = 0, trial = 0;
  bool done = false;
  double initial_distance = 0, target_distance = 0;  // m
  std::int64_t steps_spent = 0;
  double cpu_seconds_spent = 0;
  std::vector<HardenPoint> hardens;  // in the order they happened
};

struct Fig4Input {
  bool steps_budget = true;  // the budget's unit: simulated steps, else CPU seconds
  double budget_per_run = 0;
  int regimes = 0, trials = 0;
  std::vector<Fig4Run> runs;  // any order
};

// Mean ± standard error of the values at one point. se is NaN for fewer than 2 values; mean and se
// both NaN for none.
struct Fig4Cell {
  double mean = 0, se = 0;
  int n = 0;         // how many of the best runs have reached the point
  int not_done = 0;  // at the end: best runs still going
};

struct Fig4Trial {
  int trial = 0;
  int runs = 0;                 // in the group
  std::vector<int> best_runs;   // best first
  std::vector<Fig4Cell> cells;  // one per label
};

struct Fig4 {
  std::vector<std::string> labels;  // "start", "1 h", ... or "0/18", "1/18", ...; then "end"
  std::string x_label;
  bool hourly = false;
  std::vector<std::vector<Fig4Trial>> regimes;  // [regime][trial]
};

// How many of n runs a group keeps: 30 % rounded half up, at least 1 (0 for none).
int Fig4BestCount(int n);

// Fig. 4 of `input`. Pure: the same input gives the same numbers, bit for bit.
Fig4 ComputeFig4(const Fig4Input& input);

}  // namespace chainlab
