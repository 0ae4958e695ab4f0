// Tests of store/fig4.h and the views of store/fig4.sql: the best 30 % per group, the points a run
// has reached, mean and standard error, hourly points for long CPU budgets. Each test writes its
// runs and hardens into a fresh campaign database (a real SQLite file) and reads Fig. 4 back. The
// comparison with `chainlab report`'s table on a real campaign is in test_dashboard_api.py.
#include "store/fig4.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/store.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

// A harden: the target distance a run moved to, and what it had spent then.
struct HardenPoint {
  double distance_after = 0;  // m
  std::int64_t steps_spent = 0;
  double cpu_seconds_spent = 0;
};

struct Fig4Run {
  int run_id = 0;
  int regime = 0, trial = 0;
  int variant = 0;  // runs.variant (schema 6)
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
  std::vector<Fig4Run> runs;
};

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

// The campaign row Fig. 4 reads (its budget); the other columns carry no meaning here.
Status InsertCampaign(Database& db, bool steps_budget, double budget_per_run, std::int64_t runs) {
  Statement q = db.Prepare(
      "INSERT INTO campaign (id, name, config_toml, seed, budget_unit, budget_per_run, total_runs, "
      "model_fingerprint, chainlab_version, protocol_version, created_at) "
      "VALUES (1, 'fig4', '', 1, :unit, :budget, :runs, 'm', 't', 2, 'now')");
  q.Bind(":unit", steps_budget ? "steps" : "cpu_seconds").Bind(":budget", budget_per_run).Bind(":runs", runs);
  return q.Run();
}

// Harden number `seq` of run `run_id`.
Status InsertHarden(Database& db, int run_id, int seq, const HardenPoint& h) {
  Statement q = db.Prepare(
      "INSERT INTO scaffold_events (run_id, seq, kind, generation, distance_before, distance_after, "
      "steps_before, steps_after, parent_fitness, steps_spent, cpu_seconds_spent) "
      "VALUES (:id, :seq, 'harden', 0, 0, :after, 100, 100, 0, :steps, :cpu)");
  q.Bind(":id", run_id)
      .Bind(":seq", seq)
      .Bind(":after", h.distance_after)
      .Bind(":steps", h.steps_spent)
      .Bind(":cpu", h.cpu_seconds_spent);
  return q.Run();
}

// Writes `in` into a new campaign database (the schema from Store::Open, the rows by hand: only the
// columns Fig. 4 reads carry meaning) and reads its Fig. 4.
class Fig4Database {
 public:
  Fig4 Read(const Fig4Input& in, std::optional<int> variant = std::nullopt) {
    Database d = Write(in);
    auto fig = ReadFig4(d, in.regimes, in.trials, variant);
    EXPECT_TRUE(fig.ok()) << fig.status().message();
    return fig.ok() ? std::move(fig).value() : Fig4{};
  }

  // A new database holding `in`.
  Database Write(const Fig4Input& in) {
    const std::string path = dir_.File("fig4_" + std::to_string(count_++) + ".db");
    EXPECT_TRUE(Store::Open(path).ok());
    auto db = Database::Open(path, Database::Mode::kReadWrite);
    EXPECT_TRUE(db.ok());
    Database& d = db.value();
    EXPECT_TRUE(InsertCampaign(d, in.steps_budget, in.budget_per_run, static_cast<std::int64_t>(in.runs.size())).ok());
    for (const Fig4Run& r : in.runs) {
      Statement run = d.Prepare(
          "INSERT INTO runs (run_id, regime, morphology, trial, initial_distance, run_index, seed, status, "
          "parent_fitness, target_distance, evaluation_steps, generation, generations_since_event, evaluations, "
          "steps_spent, cpu_seconds_spent, lineage_length, successes, easings, rng_state, updated_at, variant) "
          "VALUES (:id, :regime, 'quadruped', :trial, :initial, 0, 0, :status, 0, :target, 100, 0, 0, 0, :steps, "
          ":cpu, 0, 0, 0, '', 0, :variant)");
      run.Bind(":id", r.run_id)
          .Bind(":variant", r.variant)
          .Bind(":regime", r.regime)
          .Bind(":trial", r.trial)
          .Bind(":initial", r.initial_distance)
          .Bind(":status", r.done ? "done" : "active")
          .Bind(":target", r.target_distance)
          .Bind(":steps", r.steps_spent)
          .Bind(":cpu", r.cpu_seconds_spent);
      EXPECT_TRUE(run.Run().ok());
      int seq = 0;
      for (const HardenPoint& h : r.hardens) EXPECT_TRUE(InsertHarden(d, r.run_id, seq++, h).ok());
    }
    return std::move(db).value();
  }

 private:
  testing::ScratchDir dir_;
  int count_ = 0;
};

// The best runs of a one-group campaign of `n` runs with distinct target distances.
std::size_t BestCountOf(Fig4Database& db, int n) {
  Fig4Input in;
  in.budget_per_run = 1800;
  in.regimes = 1;
  in.trials = 1;
  for (int id = 0; id < n; ++id) in.runs.push_back(MakeRun(id, 0, 0.01 * id, 1800));
  const Fig4 fig = db.Read(in);
  return fig.regimes.empty() ? 0 : fig.regimes[0][0].best_runs.size();
}

TEST(Fig4BestCount, ThirtyPercentRoundedHalfUpAtLeastOne) {
  Fig4Database db;
  EXPECT_EQ(BestCountOf(db, 0), 0u);
  EXPECT_EQ(BestCountOf(db, 1), 1u);
  EXPECT_EQ(BestCountOf(db, 2), 1u);
  EXPECT_EQ(BestCountOf(db, 5), 2u);  // 1.5 rounds up
  EXPECT_EQ(BestCountOf(db, 7), 2u);
  EXPECT_EQ(BestCountOf(db, 100), 30u);
}

TEST(ReadFig4, KeepsTheBestRunsWithTiesByRunIdAndAveragesThem) {
  Fig4Database db;
  Fig4Input in;
  in.budget_per_run = 1800;
  in.regimes = 1;
  in.trials = 1;
  // 7 runs: the best 2 are run 3 (0.5 m) and, of the two at 0.3 m, run 1 (the lower id).
  const double targets[] = {0.1, 0.3, 0.0, 0.5, 0.3, 0.2, 0.0};
  for (int id = 0; id < 7; ++id) in.runs.push_back(MakeRun(id, 0, targets[id], 1800));
  const Fig4 fig = db.Read(in);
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
  EXPECT_DOUBLE_EQ(fig.best_fraction, 0.3);
}

TEST(ReadFig4, APointCountsOnlyTheRunsThatReachedItAndTheLastHardenBeforeIt) {
  Fig4Database db;
  Fig4Input in;
  in.budget_per_run = 1800;  // points every 100 steps
  in.regimes = 1;
  in.trials = 1;
  // Run 0 hardened to 0.01 at 150 steps and 0.02 at 250, and has spent 320 steps (points 0..3).
  in.runs.push_back(MakeRun(0, 0, 0.02, 320, {{0.01, 150, 0}, {0.02, 250, 0}}));
  in.runs.back().done = false;
  const Fig4 fig = db.Read(in);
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

TEST(ReadFig4, ALongCpuBudgetHasHourlyPoints) {
  Fig4Database db;
  Fig4Input in;
  in.steps_budget = false;
  in.budget_per_run = 3 * 3600;  // 3 h: start, 1 h, 2 h, end
  in.regimes = 1;
  in.trials = 1;
  Fig4Run r = MakeRun(0, 0, 0.5, 0, {{0.2, 0, 1000.0}, {0.5, 0, 5000.0}});
  r.cpu_seconds_spent = 7300;
  in.runs.push_back(r);
  const Fig4 fig = db.Read(in);
  EXPECT_TRUE(fig.hourly);
  EXPECT_EQ(fig.labels, (std::vector<std::string>{"start", "1 h", "2 h", "end"}));
  const Fig4Trial& t = fig.regimes[0][0];
  EXPECT_EQ(t.cells[0].mean, 0.0);
  EXPECT_EQ(t.cells[1].mean, 0.2);
  EXPECT_EQ(t.cells[2].mean, 0.5);
  EXPECT_EQ(t.cells[3].mean, 0.5);
}

TEST(ReadFig4, GroupsAreSeparatedByRegimeAndTrial) {
  Fig4Database db;
  Fig4Input in;
  in.budget_per_run = 1800;
  in.regimes = 2;
  in.trials = 2;
  Fig4Run a = MakeRun(0, 1, 1.5, 1800);
  Fig4Run b = MakeRun(1, 0, 0.7, 1800);
  b.regime = 1;
  in.runs = {a, b};
  const Fig4 fig = db.Read(in);
  EXPECT_TRUE(fig.regimes[0][0].best_runs.empty());
  EXPECT_EQ(fig.regimes[0][1].best_runs, std::vector<int>{0});
  EXPECT_EQ(fig.regimes[1][0].best_runs, std::vector<int>{1});
  EXPECT_TRUE(std::isnan(fig.regimes[0][0].cells.back().mean));
}

// Two variants of one group, 5 runs each: the variant's figure ranks and averages its own runs
// alone (the best 2 of 5), and the figure without a variant those of all 10 (the best 3).
TEST(ReadFig4, AVariantsFigureIsMadeOfThatVariantsRunsAlone) {
  Fig4Database db;
  Fig4Input in;
  in.budget_per_run = 1800;
  in.regimes = 1;
  in.trials = 1;
  for (int id = 0; id < 10; ++id) {
    const int variant = id / 5;  // run ids 0-4: variant 0 at 0.1 .. 0.5 m; 5-9: variant 1 at 1.1 .. 1.5 m
    Fig4Run r = MakeRun(id, 0, variant + 0.1 * (id % 5 + 1), 1800);
    r.variant = variant;
    in.runs.push_back(r);
  }
  Database d = db.Write(in);
  auto first = ReadFig4(d, 1, 1, 0);
  auto second = ReadFig4(d, 1, 1, 1);
  auto all = ReadFig4(d, 1, 1);  // fig4.sql again: every run
  ASSERT_TRUE(first.ok() && second.ok() && all.ok());
  const Fig4Trial& a = first.value().regimes[0][0];
  EXPECT_EQ(a.variant, 0);
  EXPECT_EQ(a.runs, 5);
  EXPECT_EQ(a.best_runs, (std::vector<int>{4, 3}));
  EXPECT_DOUBLE_EQ(a.cells.back().mean, (0.5 + 0.4) / 2);
  const Fig4Trial& b = second.value().regimes[0][0];
  EXPECT_EQ(b.variant, 1);
  EXPECT_EQ(b.runs, 5);
  EXPECT_EQ(b.best_runs, (std::vector<int>{9, 8}));
  EXPECT_DOUBLE_EQ(b.cells.back().mean, (1.5 + 1.4) / 2);
  const Fig4Trial& c = all.value().regimes[0][0];
  EXPECT_EQ(c.runs, 10);
  EXPECT_EQ(c.best_runs, (std::vector<int>{9, 8, 7}));
  // A variant without runs: an empty figure.
  auto none = ReadFig4(d, 1, 1, 2);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none.value().regimes[0][0].best_runs.empty());
  EXPECT_TRUE(std::isnan(none.value().regimes[0][0].cells.back().mean));
}

TEST(ReadFig4, WorksOnAReadOnlyConnectionAndTwice) {
  testing::ScratchDir dir;
  const std::string path = dir.File("ro.db");
  ASSERT_TRUE(Store::Open(path).ok());
  {
    auto rw = Database::Open(path, Database::Mode::kReadWrite);
    ASSERT_TRUE(rw.ok());
    ASSERT_TRUE(InsertCampaign(rw.value(), true, 1800, 0).ok());
  }
  auto ro = Database::Open(path, Database::Mode::kReadOnly);
  ASSERT_TRUE(ro.ok());
  for (int i = 0; i < 2; ++i) {
    auto fig = ReadFig4(ro.value(), 1, 1);
    ASSERT_TRUE(fig.ok()) << fig.status().message();
    EXPECT_EQ(fig.value().labels.size(), 19u);
    EXPECT_TRUE(fig.value().regimes[0][0].best_runs.empty());
  }
}

TEST(ReadFig4, AHardenOfARunTheRunsTableLacksIsAnError) {
  testing::ScratchDir dir;
  const std::string path = dir.File("damaged.db");
  ASSERT_TRUE(Store::Open(path).ok());
  auto db = Database::Open(path, Database::Mode::kReadWrite);
  ASSERT_TRUE(db.ok());
  ASSERT_TRUE(InsertCampaign(db.value(), true, 1800, 0).ok());
  ASSERT_TRUE(InsertHarden(db.value(), 7, 0, {0.01, 10, 0}).ok());
  auto fig = ReadFig4(db.value(), 1, 1);
  ASSERT_FALSE(fig.ok());
  EXPECT_NE(fig.status().message().find("scaffold event of run 7, which the runs table lacks"), std::string::npos);
}

}  // namespace
}  // namespace chainlab
