// Tests of the dashboard's campaign JSON (dashboard/campaign_json.h) and the variants' comparison
// (dashboard/variant_comparison.h) on real campaign databases read through store/campaign_reader.h,
// each number checked against the same quantity by SQL on the file: the variants, each run's
// variant, Fig. 4 per variant, the distances, medians and runs past 2.5 and 3.0 m per variant, and
// the runs paired by place. The campaigns are made by the store (runs as created) with their
// target distances set by raw SQL to what a campaign might have reached.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "dashboard/campaign_json.h"
#include "dashboard/variant_comparison.h"
#include "tests/store/store_test_util.h"

namespace chainlab {
namespace {

using namespace store_testing;
using nlohmann::json;

// 2 trials x 3 variants x 3 runs: every run's target distance set by its id, the run ids 4 and 13
// at 2.50 m as a sum of 0.01 m steps (2.4999999999999907 as a double: 250 cm, past 2.5 m), the run
// ids 5 and 14 at 3.0 m, some done.
class VariantsCampaign : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = VariantsConfig(3, 3);
    store_ = CreateVariantsStore(dir_.File("v.db"), config_);
    ASSERT_TRUE(store_);
    double summed = 0;
    for (int i = 0; i < 250; ++i) summed += 0.01;
    ASSERT_LT(summed, 2.5);
    Database raw = Raw(*store_);
    // (A run past `initial` has a parent: a quadruped's 1672 bytes, its genes not read here.)
    ASSERT_TRUE(raw.Exec("UPDATE runs SET target_distance = initial_distance + 0.07 * run_id, "
                         "status = CASE WHEN run_id % 4 = 0 THEN 'done' ELSE 'child' END, "
                         "parent_genome = zeroblob(1672)")
                    .ok());
    Statement q = raw.Prepare(
        "UPDATE runs SET target_distance = CASE WHEN run_id IN (4, 13) THEN :summed ELSE 3.0 END "
        "WHERE run_id IN (4, 5, 13, 14)");
    q.Bind(":summed", summed);
    ASSERT_TRUE(q.Run().ok());
    auto reader = CampaignReader::Open(store_->path());
    ASSERT_TRUE(reader.ok()) << reader.status().message();
    reader_ = std::move(reader).value();
    raw_ = Raw(*store_);
  }

  // The first column of every row of `sql`, with `binds` (name, value) bound, as integers or doubles.
  std::vector<std::int64_t> Ints(const std::string& sql, std::vector<std::pair<const char*, std::int64_t>> binds) {
    Statement q = raw_.Prepare(sql);
    for (const auto& [name, value] : binds) q.Bind(name, value);
    std::vector<std::int64_t> out;
    while (q.Step()) out.push_back(q.Int(0));
    EXPECT_TRUE(q.error().ok()) << q.error().message();
    return out;
  }
  std::vector<double> Reals(const std::string& sql, std::vector<std::pair<const char*, std::int64_t>> binds) {
    Statement q = raw_.Prepare(sql);
    for (const auto& [name, value] : binds) q.Bind(name, value);
    std::vector<double> out;
    while (q.Step()) out.push_back(q.Real(0));
    EXPECT_TRUE(q.error().ok()) << q.error().message();
    return out;
  }

  ScratchDir dir_;
  CampaignConfig config_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<CampaignReader> reader_;
  Database raw_;
};

TEST(Median, OfNoneOddAndEvenCounts) {
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_EQ(Median({3.0}), 3.0);
  EXPECT_EQ(Median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(Median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(Median({2.0, 2.0, 9.0}), 2.0);
}

TEST_F(VariantsCampaign, CampaignJsonCarriesTheVariantsAsTheTableHasThem) {
  auto snapshot = reader_->Snapshot(kRateWindowSeconds);
  ASSERT_TRUE(snapshot.ok()) << snapshot.status().message();
  const json c = CampaignJson(snapshot.value(), 0);
  Statement q = raw_.Prepare("SELECT variant, name, settings FROM variants ORDER BY variant");
  json expected = json::array();
  while (q.Step()) expected.push_back({{"variant", q.Int(0)}, {"name", q.Text(1)}, {"settings", q.Text(2)}});
  EXPECT_EQ(c["variants"], expected);
  ASSERT_EQ(c["variants"].size(), 3u);
  EXPECT_EQ(c["variants"][2]["settings"], "model.fitness_form = \"eqn3\"");
  EXPECT_EQ(c["layout_version"], 0);
  EXPECT_EQ(c["total_runs"], Ints("SELECT count(*) FROM runs", {})[0]);
  EXPECT_EQ(c["runs_done"], Ints("SELECT count(*) FROM runs WHERE status = 'done'", {})[0]);
}

TEST_F(VariantsCampaign, RunsJsonCarriesEachRunsVariantAndCentimetres) {
  auto runs = reader_->Runs();
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  const json r = RunsJson(runs.value());
  const auto variants = Ints("SELECT variant FROM run_state ORDER BY run_id", {});
  const auto cm = Ints("SELECT target_cm FROM run_state ORDER BY run_id", {});
  ASSERT_EQ(r.size(), variants.size());
  ASSERT_EQ(r.size(), 18u);
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_EQ(r[i]["variant"], variants[i]) << "run " << i;
    EXPECT_EQ(r[i]["target_cm"], cm[i]) << "run " << i;
  }
  EXPECT_EQ(r[4]["target_cm"], 250);
  EXPECT_LT(r[4]["target_distance"].get<double>(), 2.5);
}

TEST_F(VariantsCampaign, TheComparisonEqualsSqlPerTrialAndVariant) {
  auto data = reader_->Variants();
  ASSERT_TRUE(data.ok()) << data.status().message();
  const json j = VariantComparisonJson(data.value());
  EXPECT_EQ(j["thresholds_m"], json::array({2.5, 3.0}));
  ASSERT_EQ(j["variants"].size(), 3u);
  ASSERT_EQ(j["groups"].size(), 2u);  // one regime, two trials
  int past_25 = 0, past_30 = 0;
  for (const json& g : j["groups"]) {
    const std::int64_t regime = g["regime"], trial = g["trial"];
    ASSERT_EQ(g["variants"].size(), 3u);
    for (std::int64_t v = 0; v < 3; ++v) {
      const json& e = g["variants"][v];
      const std::vector<std::pair<const char*, std::int64_t>> where = {
          {":regime", regime}, {":trial", trial}, {":variant", v}};
      const std::string from = " FROM run_state WHERE regime = :regime AND trial = :trial AND variant = :variant";
      EXPECT_EQ(e["variant"], v);
      EXPECT_EQ(e["run_ids"], json(Ints("SELECT run_id" + from + " ORDER BY run_index", where)));
      const std::vector<double> distances = Reals("SELECT target_distance" + from + " ORDER BY run_index", where);
      EXPECT_EQ(e["distances"], json(distances));
      EXPECT_EQ(e["runs"], Ints("SELECT count(*)" + from, where)[0]);
      EXPECT_EQ(e["done"], Ints("SELECT count(*)" + from + " AND status = 'done'", where)[0]);
      // The median: the middle one of SQL's sorted distances (3 runs).
      const std::vector<double> sorted = Reals("SELECT target_distance" + from + " ORDER BY target_distance", where);
      ASSERT_EQ(sorted.size(), 3u);
      EXPECT_EQ(e["median"], sorted[1]);
      const std::int64_t p25 = Ints("SELECT count(*)" + from + " AND target_cm >= 250", where)[0];
      const std::int64_t p30 = Ints("SELECT count(*)" + from + " AND target_cm >= 300", where)[0];
      EXPECT_EQ(e["past"], json::array({p25, p30}));
      past_25 += static_cast<int>(p25);
      past_30 += static_cast<int>(p30);
    }
    // Pairs: one per run index, each variant's run at that place.
    ASSERT_EQ(g["pairs"].size(), 3u);
    for (const json& pair : g["pairs"]) {
      const std::int64_t index = pair["run_index"];
      EXPECT_EQ(pair["run_ids"],
                json(Ints("SELECT run_id FROM runs WHERE regime = :regime AND trial = :trial AND run_index = :index "
                          "ORDER BY variant",
                          {{":regime", regime}, {":trial", trial}, {":index", index}})));
      EXPECT_EQ(pair["distances"],
                json(Reals("SELECT target_distance FROM runs WHERE regime = :regime AND trial = :trial AND "
                           "run_index = :index ORDER BY variant",
                           {{":regime", regime}, {":trial", trial}, {":index", index}})));
    }
  }
  // The 2.50 m summed from 0.01 m steps counts as past 2.5 m; the data has runs past each.
  EXPECT_EQ(past_25, Ints("SELECT count(*) FROM run_state WHERE target_cm >= 250", {})[0]);
  EXPECT_EQ(past_30, Ints("SELECT count(*) FROM run_state WHERE target_cm >= 300", {})[0]);
  EXPECT_GT(past_25, past_30);
  EXPECT_GT(past_30, 0);
  EXPECT_EQ(Ints("SELECT count(*) FROM runs WHERE target_distance >= 2.5", {})[0], past_25 - 2);  // 4 and 13
}

TEST_F(VariantsCampaign, Fig4JsonHasEachVariantsFigureAsSqlRanksItsRuns) {
  auto figures = reader_->Fig4Tables();
  ASSERT_TRUE(figures.ok()) << figures.status().message();
  const json f = Fig4Json(figures.value());
  ASSERT_EQ(f["variants"].size(), 3u);
  ASSERT_EQ(f["regimes"].size(), 1u);
  const json& trials = f["regimes"][0]["trials"];
  ASSERT_EQ(trials.size(), 6u);  // 2 trials x 3 variants, trial then variant
  for (std::size_t k = 0; k < trials.size(); ++k) {
    const json& t = trials[k];
    const std::int64_t trial = static_cast<std::int64_t>(k / 3), variant = static_cast<std::int64_t>(k % 3);
    EXPECT_EQ(t["trial"], trial);
    EXPECT_EQ(t["variant"], variant);
    const std::vector<std::pair<const char*, std::int64_t>> where = {{":trial", trial}, {":variant", variant}};
    const std::string from = " FROM runs WHERE regime = 0 AND trial = :trial AND variant = :variant";
    EXPECT_EQ(t["runs"], Ints("SELECT count(*)" + from, where)[0]);
    // The best 30 % of 3 runs: 1 (rounded half up, at least one), by distance, ties by run id.
    const std::vector<std::int64_t> best =
        Ints("SELECT run_id" + from + " ORDER BY target_distance DESC, run_id LIMIT 1", where);
    EXPECT_EQ(t["best_runs"], json(best));
    const double end = Reals("SELECT max(target_distance)" + from, where)[0];
    EXPECT_EQ(t["cells"].back()["mean"], end);
    EXPECT_EQ(t["initial_distance"], config_.initial_distances[static_cast<std::size_t>(trial)]);
  }
}

TEST(CampaignJson, ACampaignWithoutVariantsHasOneDefaultVariantAndTodaysFig4) {
  ScratchDir dir;
  auto store = CreateStore(dir.File("plain.db"), StoreConfig());
  ASSERT_TRUE(store);
  auto reader = CampaignReader::Open(store->path());
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  auto snapshot = reader.value()->Snapshot(kRateWindowSeconds);
  ASSERT_TRUE(snapshot.ok()) << snapshot.status().message();
  EXPECT_EQ(CampaignJson(snapshot.value(), 0)["variants"],
            json::array({{{"variant", 0}, {"name", "default"}, {"settings", ""}}}));
  auto figures = reader.value()->Fig4Tables();
  ASSERT_TRUE(figures.ok()) << figures.status().message();
  const json f = Fig4Json(figures.value());
  ASSERT_EQ(f["regimes"].size(), 2u);
  for (const json& r : f["regimes"]) {
    ASSERT_EQ(r["trials"].size(), 2u);  // one entry per trial, as before variants
    EXPECT_EQ(r["trials"][1]["trial"], 1);
    EXPECT_EQ(r["trials"][1]["variant"], 0);
    EXPECT_EQ(r["trials"][1]["runs"], 1);
  }
  auto data = reader.value()->Variants();
  ASSERT_TRUE(data.ok());
  const json j = VariantComparisonJson(data.value());
  ASSERT_EQ(j["groups"].size(), 4u);
  EXPECT_EQ(j["groups"][3]["variants"][0]["run_ids"], json::array({3}));
  EXPECT_EQ(j["groups"][3]["pairs"][0]["run_ids"], json::array({3}));
}

// A campaign grown from [0.0, 3.0] by 1.0 m (`chainlab grow --add-trials 1.0`): its config lists
// 0.0, 3.0, 1.0, and /api/fig4 and /api/variants list its trials by distance, 0.0, 1.0, 3.0 (the
// paper's trials 1, 3, 7), each with its own position, runs and distance as SQL has them.
TEST(CampaignJson, TrialsAreListedByDistanceWhateverTheConfigsOrder) {
  ScratchDir dir;
  auto config = ParseCampaignConfig(
      "[campaign]\nname = \"grown\"\nseed = 35\nregimes = [\"quadruped\"]\ninitial_distances = [0.0, 3.0, 1.0]\n"
      "runs_per_trial = 4\n[budget]\nunit = \"steps\"\nper_run = 1000\n",
      "grown config");
  ASSERT_TRUE(config.ok()) << config.status().message();
  auto store = CreateStore(dir.File("grown.db"), config.value());
  ASSERT_TRUE(store);
  Database raw = Raw(*store);
  ASSERT_TRUE(raw.Exec("UPDATE runs SET target_distance = initial_distance + 0.05 * run_id").ok());
  auto reader = CampaignReader::Open(store->path());
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  const std::vector<double> by_distance = {0.0, 1.0, 3.0};
  const std::vector<int> positions = {0, 2, 1};

  auto figures = reader.value()->Fig4Tables();
  ASSERT_TRUE(figures.ok()) << figures.status().message();
  const json f = Fig4Json(figures.value());
  const json& trials = f["regimes"][0]["trials"];
  ASSERT_EQ(trials.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(trials[k]["initial_distance"], by_distance[k]);
    EXPECT_EQ(trials[k]["trial"], positions[k]);
    Statement best = raw.Prepare("SELECT run_id FROM runs WHERE trial = :trial ORDER BY target_distance DESC, run_id");
    best.Bind(":trial", positions[k]);
    ASSERT_TRUE(best.Step());
    EXPECT_EQ(trials[k]["best_runs"][0], best.Int(0));  // the best of 4 runs (30 %, rounded half up: 1)
    Statement d = raw.Prepare("SELECT DISTINCT initial_distance FROM runs WHERE trial = :trial");
    d.Bind(":trial", positions[k]);
    ASSERT_TRUE(d.Step());
    EXPECT_EQ(d.Real(0), by_distance[k]);
  }

  auto data = reader.value()->Variants();
  ASSERT_TRUE(data.ok()) << data.status().message();
  const json j = VariantComparisonJson(data.value());
  ASSERT_EQ(j["groups"].size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(j["groups"][k]["trial"], positions[k]);
    EXPECT_EQ(j["groups"][k]["initial_distance"], by_distance[k]);
    Statement ids = raw.Prepare("SELECT run_id FROM runs WHERE trial = :trial ORDER BY run_index");
    ids.Bind(":trial", positions[k]);
    std::vector<std::int64_t> expected;
    while (ids.Step()) expected.push_back(ids.Int(0));
    EXPECT_EQ(j["groups"][k]["variants"][0]["run_ids"], json(expected));
  }
  auto snapshot = reader.value()->Snapshot(kRateWindowSeconds);
  ASSERT_TRUE(snapshot.ok());
  const json c = CampaignJson(snapshot.value(), 0);
  EXPECT_EQ(c["initial_distances"], json::array({0.0, 3.0, 1.0}));  // the config's own order
  EXPECT_EQ(c["trial_numbers"], json::array({1, 7, 3}));
}

}  // namespace
}  // namespace chainlab
