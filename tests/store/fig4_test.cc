// Tests of dashboard/fig4.h: the best 30 % per group, the points a run has reached, mean and
// standard error, hourly points for long CPU budgets. The comparison with `chainlab report`'s table
// on a real campaign is in test_dashboard_api.py.
#include "dashboard/fig4.h"

#include <gtest/gtest.h>

#include <cmath>

namespace chainlab {
namespace {

Fig4Run MakeRun(int id, int trial, double target, std::int64_t steps, std::vector<HardenPoint> hardens = {}) {
  Fig4Run r;
  r.run_id = id;
  r.trial = trial;
  r.target_distance = target;
  r.steps_spent = steps;
  r.done = true;
  r.hardens = std::move(hardens);
  return r;
}

TEST(Fig4BestCount, ThirtyPercentRoundedHalfUpAtLeastOne) {
  EXPECT_EQ(Fig4BestCount(0), 0);
  EXPECT_EQ(Fig4BestCount(1), 1);
  EXPECT_EQ(Fig4BestCount(2), 1);
  EXPECT_EQ(Fig4BestCount(5), 2);  // 1.5 rounds up
  EXPECT_EQ(Fig4BestCount(7), 2);
  EXPECT_EQ(Fig4BestCount(100), 30);
}

TEST(ComputeFig4, KeepsTheBestRunsWithTiesByRunIdAndAveragesThem) {
  Fig4Input in;
  in.budget_per_run = 1800;
  in.regimes = 1;
  in.trials = 1;
  // 7 runs: the best 2 are run 3 (0.5 m) and, of the two at 0.3 m, run 1 (the lower id).
  const double targets[] = {0.1, 0.3, 0.0, 0.5, 0.3, 0.2, 0.0};
  for (int id = 0; id < 7; ++id) in.runs.push_back(MakeRun(id, 0, targets[id], 1800));
  const Fig4 fig = ComputeFig4(in);
  ASSERT_EQ(fig.regimes.size(), 1u);
  const Fig4Trial& t = fig.regimes[0][0];
  EXPECT_EQ(t.runs, 7);
  EXPECT_EQ(t.best_runs, (std::vector<int>{3, 1}));
  ASSERT_EQ(t.cells.size(), 19u);  // 0/18 .. 17/18, end
  EXPECT_EQ(fig.labels.front(), "0/18");
  EXPECT_EQ(fig.labels.back(), "end");
  const Fig4Cell& end = t.cells.back();
  EXPECT_DOUBLE_EQ(end.mean, 0.4);
  EXPECT_NEAR(end.se, 0.1, 1e-12);  // sd 0.1414, / sqrt(2)
  EXPECT_EQ(end.n, 2);
  EXPECT_EQ(end.not_done, 0);
}

TEST(ComputeFig4, APointCountsOnlyTheRunsThatReachedItAndTheLastHardenBeforeIt) {
  Fig4Input in;
  in.budget_per_run = 1800;  // points every 100 steps
  in.regimes = 1;
  in.trials = 1;
  // Run 0 hardened to 0.01 at 150 steps and 0.02 at 250, and has spent 320 steps (points 0..3).
  in.runs.push_back(MakeRun(0, 0, 0.02, 320, {{0.01, 150, 0}, {0.02, 250, 0}}));
  in.runs.back().done = false;
  const Fig4 fig = ComputeFig4(in);
  const Fig4Trial& t = fig.regimes[0][0];
  EXPECT_EQ(t.cells[0].mean, 0.0);
  EXPECT_EQ(t.cells[1].mean, 0.0);   // 100 steps: before the first harden
  EXPECT_EQ(t.cells[2].mean, 0.01);  // 200
  EXPECT_EQ(t.cells[3].mean, 0.02);  // 300
  EXPECT_EQ(t.cells[3].n, 1);
  EXPECT_EQ(t.cells[4].n, 0);  // 400: not reached
  EXPECT_TRUE(std::isnan(t.cells[4].mean));
  EXPECT_TRUE(std::isnan(t.cells[3].se));  // one value: no standard error
  EXPECT_EQ(t.cells.back().not_done, 1);
}

TEST(ComputeFig4, ALongCpuBudgetHasHourlyPoints) {
  Fig4Input in;
  in.steps_budget = false;
  in.budget_per_run = 3 * 3600;  // 3 h: start, 1 h, 2 h, end
  in.regimes = 1;
  in.trials = 1;
  Fig4Run r = MakeRun(0, 0, 0.5, 0, {{0.2, 0, 1000.0}, {0.5, 0, 5000.0}});
  r.cpu_seconds_spent = 7300;
  in.runs.push_back(r);
  const Fig4 fig = ComputeFig4(in);
  EXPECT_TRUE(fig.hourly);
  EXPECT_EQ(fig.labels, (std::vector<std::string>{"start", "1 h", "2 h", "end"}));
  const Fig4Trial& t = fig.regimes[0][0];
  EXPECT_EQ(t.cells[0].mean, 0.0);
  EXPECT_EQ(t.cells[1].mean, 0.2);
  EXPECT_EQ(t.cells[2].mean, 0.5);
  EXPECT_EQ(t.cells[3].mean, 0.5);
}

TEST(ComputeFig4, GroupsAreSeparatedByRegimeAndTrial) {
  Fig4Input in;
  in.budget_per_run = 1800;
  in.regimes = 2;
  in.trials = 2;
  Fig4Run a = MakeRun(0, 1, 1.5, 1800);
  Fig4Run b = MakeRun(1, 0, 0.7, 1800);
  b.regime = 1;
  in.runs = {a, b};
  const Fig4 fig = ComputeFig4(in);
  EXPECT_TRUE(fig.regimes[0][0].best_runs.empty());
  EXPECT_EQ(fig.regimes[0][1].best_runs, std::vector<int>{0});
  EXPECT_EQ(fig.regimes[1][0].best_runs, std::vector<int>{1});
  EXPECT_TRUE(std::isnan(fig.regimes[0][0].cells.back().mean));
}

}  // namespace
}  // namespace chainlab
