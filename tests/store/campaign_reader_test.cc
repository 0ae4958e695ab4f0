// Tests of store/campaign_reader.h beyond what the dashboard's tests see through HTTP: the variants
// and each run's variant read as SQL has them, and a reader that follows a campaign grown (a
// variant and runs added, the runs renumbered) or migrated while it is open. Real SQLite files in a
// scratch folder; the writes beside the reader are the store's (GrowCampaign, a migration) or raw
// SQL that sets what a campaign would have reached.
#include "store/campaign_reader.h"

#include "campaign/growth.h"
#include "store/schema.h"
#include "tests/store/store_test_util.h"

namespace chainlab {
namespace {

using namespace store_testing;

std::unique_ptr<CampaignReader> OpenReader(const std::string& path) {
  auto reader = CampaignReader::Open(path);
  EXPECT_TRUE(reader.ok()) << reader.status().message();
  return reader.ok() ? std::move(reader).value() : nullptr;
}

// Every run's target distance set to 0.5 m + 1 cm per run id (a value that tells the runs apart).
void SetDistancesByRunId(Store& store) {
  ASSERT_TRUE(Raw(store).Exec("UPDATE runs SET target_distance = 0.5 + 0.01 * run_id").ok());
}

TEST(CampaignReader, ReadsTheVariantsAndEachRunsVariantAsSqlHasThem) {
  ScratchDir dir;
  const CampaignConfig config = VariantsConfig(2, 3);
  auto store = CreateVariantsStore(dir.File("v.db"), config);
  ASSERT_TRUE(store);
  // 2.50 m as a sum of 0.01 m steps: below 2.5 as a double, 250 cm.
  double summed = 0;
  for (int i = 0; i < 250; ++i) summed += 0.01;
  ASSERT_LT(summed, 2.5);
  {
    Database raw = Raw(*store);
    Statement q = raw.Prepare("UPDATE runs SET target_distance = :d WHERE run_id = 5");
    q.Bind(":d", summed);
    ASSERT_TRUE(q.Run().ok());
  }
  auto reader = OpenReader(store->path());
  ASSERT_TRUE(reader);
  auto data = reader->Variants();
  ASSERT_TRUE(data.ok()) << data.status().message();
  const VariantRuns& v = data.value();

  Database raw = Raw(*store);
  Statement variants = raw.Prepare("SELECT variant, name, settings, model_fingerprint FROM variants ORDER BY variant");
  std::size_t k = 0;
  for (; variants.Step(); ++k) {
    ASSERT_LT(k, v.variants.size());
    EXPECT_EQ(v.variants[k].variant, variants.Int(0));
    EXPECT_EQ(v.variants[k].name, variants.Text(1));
    EXPECT_EQ(v.variants[k].settings, variants.Text(2));
    EXPECT_EQ(v.variants[k].model_fingerprint, variants.Text(3));
  }
  EXPECT_EQ(k, 3u);
  EXPECT_EQ(v.variants[1].name, "sensor_back");
  EXPECT_EQ(v.variants[1].settings, "model.back_sensor_x = 0.9");
  EXPECT_EQ(v.variants[0].settings, "");

  Statement runs = raw.Prepare("SELECT run_id, variant, run_index, trial, target_cm FROM run_state ORDER BY run_id");
  k = 0;
  for (; runs.Step(); ++k) {
    ASSERT_LT(k, v.runs.size());
    EXPECT_EQ(v.runs[k].run_id, runs.Int(0));
    EXPECT_EQ(v.runs[k].variant, runs.Int(1));
    EXPECT_EQ(v.runs[k].run_index, runs.Int(2));
    EXPECT_EQ(v.runs[k].trial, runs.Int(3));
    EXPECT_EQ(v.runs[k].target_cm, runs.Int(4));
  }
  EXPECT_EQ(k, 12u);                // 2 trials x 3 variants x 2 runs
  EXPECT_EQ(v.runs[5].variant, 2);  // run ids: trial, then variant, then index
  EXPECT_EQ(v.runs[5].target_cm, 250);
  EXPECT_EQ(v.layout->version, 0);
  EXPECT_EQ(v.layout->config.variant_count(), 3);
}

TEST(CampaignReader, FollowsACampaignGrownWhileItIsOpen) {
  ScratchDir dir;
  const CampaignConfig current = VariantsConfig(2, 2);
  auto store = CreateVariantsStore(dir.File("grow.db"), current);
  ASSERT_TRUE(store);
  SetDistancesByRunId(*store);
  auto reader = OpenReader(store->path());
  ASSERT_TRUE(reader);
  auto before = reader->Variants();
  ASSERT_TRUE(before.ok()) << before.status().message();
  ASSERT_EQ(before.value().runs.size(), 8u);
  ASSERT_EQ(before.value().variants.size(), 2u);
  const auto old_layout = reader->layout();

  // A third variant and a third run per trial and variant: 2 x 3 x 3 = 18 runs, renumbered.
  const CampaignConfig grown = VariantsConfig(3, 3);
  auto changes = GrowthChanges(current, grown);
  ASSERT_TRUE(changes.ok()) << changes.status().message();
  ASSERT_TRUE(store->GrowCampaign(current, grown, changes.value(), MadeUpVariantFingerprints(grown)).ok());

  auto after = reader->Variants();
  ASSERT_TRUE(after.ok()) << after.status().message();
  const VariantRuns& v = after.value();
  EXPECT_EQ(v.layout->version, 1);
  EXPECT_EQ(v.layout->config.variant_count(), 3);
  EXPECT_EQ(v.layout->config.runs_per_trial, 3);
  EXPECT_EQ(reader->layout(), v.layout);
  EXPECT_EQ(old_layout->config.variant_count(), 2);  // what an earlier answer was made under stays as it was
  ASSERT_EQ(v.variants.size(), 3u);
  EXPECT_EQ(v.variants[2].name, "eqn3");
  ASSERT_EQ(v.runs.size(), 18u);
  // Each old run is where GrownRunId puts it, with its distance; the added runs are new.
  for (const RunRecord& old : before.value().runs) {
    const int id = GrownRunId(current, grown, static_cast<int>(old.run_id));
    const RunRecord& now = v.runs[static_cast<std::size_t>(id)];
    EXPECT_EQ(now.run_id, id);
    EXPECT_EQ(now.variant, old.variant);
    EXPECT_EQ(now.run_index, old.run_index);
    EXPECT_EQ(now.trial, old.trial);
    EXPECT_EQ(now.target_distance, old.target_distance) << "old run " << old.run_id;
  }
  EXPECT_NE(before.value().runs[2].run_id, GrownRunId(current, grown, 2));  // renumbered indeed
  // The other reads follow too.
  auto snapshot = reader->Snapshot(60);
  ASSERT_TRUE(snapshot.ok()) << snapshot.status().message();
  EXPECT_EQ(snapshot.value().campaign.total_runs, 18);
  EXPECT_EQ(snapshot.value().totals.runs, 18);
  EXPECT_EQ(snapshot.value().variants.size(), 3u);
  auto figures = reader->Fig4Tables();
  ASSERT_TRUE(figures.ok()) << figures.status().message();
  ASSERT_EQ(figures.value().figures.size(), 3u);
  EXPECT_EQ(figures.value().figures[2].regimes[0][0].runs, 3);  // the new variant's runs of trial 1
  EXPECT_EQ(figures.value().figures[2].regimes[0][0].variant, 2);
  // Nothing changed since: the same layout.
  ASSERT_TRUE(reader->Runs().ok());
  EXPECT_EQ(reader->layout()->version, 1);
}

TEST(CampaignReader, ReadsASchema5CampaignAsOneVariantAndFollowsItsMigration) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  const std::string path = dir.File("old.db");
  {
    auto store = CreateStore(path, config);
    ASSERT_TRUE(store);
    DowngradeToSchema5(*store);
  }
  auto reader = OpenReader(path);
  ASSERT_TRUE(reader);
  auto old = reader->Variants();
  ASSERT_TRUE(old.ok()) << old.status().message();
  EXPECT_EQ(old.value().layout->schema_version, 5);
  ASSERT_EQ(old.value().variants.size(), 1u);
  EXPECT_EQ(old.value().variants[0].name, "default");
  EXPECT_EQ(old.value().variants[0].model_fingerprint, kFingerprint);
  ASSERT_EQ(old.value().runs.size(), 4u);
  for (const RunRecord& r : old.value().runs) EXPECT_EQ(r.variant, 0);
  auto figures = reader->Fig4Tables();
  ASSERT_TRUE(figures.ok()) << figures.status().message();
  ASSERT_EQ(figures.value().figures.size(), 1u);
  EXPECT_EQ(figures.value().figures[0].regimes[1][0].runs, 1);

  ASSERT_TRUE(Store::Open(path).ok());  // a read-write open migrates it to schema 6
  auto migrated = reader->Variants();
  ASSERT_TRUE(migrated.ok()) << migrated.status().message();
  EXPECT_EQ(migrated.value().layout->schema_version, kSchemaVersion);
  EXPECT_EQ(migrated.value().layout->version, 1);
  ASSERT_EQ(migrated.value().variants.size(), 1u);
  EXPECT_EQ(migrated.value().variants[0].name, "default");
}

TEST(CampaignReader, AStoredConfigThatNoLongerParsesIsAnErrorOfEveryRead) {
  ScratchDir dir;
  auto store = CreateVariantsStore(dir.File("bad.db"), VariantsConfig(1, 2));
  ASSERT_TRUE(store);
  auto reader = OpenReader(store->path());
  ASSERT_TRUE(reader);
  ASSERT_TRUE(Raw(*store).Exec("UPDATE campaign SET config_toml = '[campaign' WHERE id = 1").ok());
  auto runs = reader->Runs();
  ASSERT_FALSE(runs.ok());
  EXPECT_TRUE(Contains(runs.status().message(), "bad.db (stored config)"));
  EXPECT_FALSE(reader->Snapshot(60).ok());
  EXPECT_EQ(reader->layout()->version, 0);  // the last layout that parsed
}

}  // namespace
}  // namespace chainlab
