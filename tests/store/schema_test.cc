// Tests of store/schema.h as Store::Open applies it: a new file's tables and views, the refusal of
// files that are not this chainlab's database, and migrations from older schemas. Every database
// lives in a scratch directory of the test, removed afterwards.
#include "store/schema.h"

#include "tests/store/store_test_util.h"

namespace chainlab {
namespace {

using namespace store_testing;

// Older schemas, one step down at a time from DowngradeToSchema5 (store_test_util.h).
void DowngradeToSchema4(Store& store) {
  DowngradeToSchema5(store);
  ASSERT_TRUE(Raw(store)
                  .Exec("ALTER TABLE workers DROP COLUMN results_self_confirmed; "
                        "ALTER TABLE workers DROP COLUMN results_unconfirmed; "
                        "ALTER TABLE workers DROP COLUMN unconfirmed_runs; DROP TABLE unconfirmed_results; "
                        "UPDATE schema_version SET version = 4")
                  .ok());
}

void DowngradeToSchema3(Store& store) {
  DowngradeToSchema4(store);
  ASSERT_TRUE(Raw(store)
                  .Exec("ALTER TABLE campaign DROP COLUMN numerics_fingerprint; "
                        "ALTER TABLE workers DROP COLUMN numerics_fingerprint; ALTER TABLE workers DROP COLUMN cpu; "
                        "ALTER TABLE workers DROP COLUMN peer_address; ALTER TABLE master_progress DROP COLUMN waiting; "
                        "ALTER TABLE runs DROP COLUMN resume_status; "
                        "DROP TABLE door_refusals; DROP TABLE campaign_changes; UPDATE schema_version SET version = 3")
                  .ok());
}

void DowngradeToSchema2(Store& store) {
  DowngradeToSchema3(store);
  std::string sql;
  for (const char* column :
       {"speculative_dispatched", "speculative_applied", "speculative_wasted", "wasted_steps", "wasted_cpu_seconds"}) {
    sql += std::string("ALTER TABLE runs DROP COLUMN ") + column + "; ";
  }
  for (const char* column : {"worker_group", "public_key", "status", "cut_off_reason", "cut_off_at", "results_rejected",
                             "results_verified", "disagreements"}) {
    sql += std::string("ALTER TABLE workers DROP COLUMN ") + column + "; ";
  }
  sql +=
      "DROP TABLE worker_rejections; DROP TABLE disagreements; DROP TABLE master_progress; "
      "UPDATE schema_version SET version = 2";
  ASSERT_TRUE(Raw(store).Exec(sql).ok());
}

// And into the schema-1 database before that (schema 2 only added the reevaluations table and the
// two evaluation_ordinal columns).
void DowngradeToSchema1(Store& store) {
  DowngradeToSchema2(store);
  ASSERT_TRUE(Raw(store)
                  .Exec("DROP TABLE reevaluations; ALTER TABLE lineage DROP COLUMN evaluation_ordinal; "
                        "ALTER TABLE successes DROP COLUMN evaluation_ordinal; "
                        "UPDATE schema_version SET version = 1")
                  .ok());
}

TEST(StoreSchema, NewFileGetsEveryTableAndView) {
  ScratchDir dir;
  const std::string path = dir.File("new.db");
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  std::map<std::string, std::string> objects;  // name -> type
  Database raw = Raw(*store);
  Statement q = raw.Prepare("SELECT name, type FROM sqlite_schema WHERE name NOT LIKE 'sqlite_%'");
  ASSERT_TRUE(q.ok());
  while (q.Step()) objects[q.Text(0)] = q.Text(1);
  for (const char* table : {"campaign", "runs", "lineage", "scaffold_events", "successes", "reevaluations", "workers",
                            "evaluations", "schema_version"}) {
    EXPECT_EQ(objects[table], "table") << table;
  }
  for (const char* view : {"run_state", "run_performance_hourly", "run_performance_by_share"}) {
    EXPECT_EQ(objects[view], "view") << view;
  }
  EXPECT_EQ(Count(*store, "SELECT version FROM schema_version"), kSchemaVersion);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM schema_version"), 1);
  EXPECT_EQ(Count(*store, "PRAGMA application_id"), kApplicationId);
  EXPECT_FALSE(store->HasCampaign());
  store.reset();
  // And it opens again as a chainlab database.
  EXPECT_TRUE(OpenStore(path));
}

TEST(StoreSchema, EmptyFileGetsTheSchema) {
  ScratchDir dir;
  const std::string path = dir.File("empty.db");
  WriteBytes(path, {});
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'runs'"), 1);
}

TEST(StoreRefusal, FileOfRandomBytesIsNotAnSqliteDatabase) {
  ScratchDir dir;
  const std::string path = dir.File("random.bin");
  Rng rng(5);
  std::vector<std::uint8_t> bytes(8192);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(rng.Next());
  WriteBytes(path, bytes);
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), path));
  EXPECT_TRUE(Contains(store.status().message(), "not an SQLite database"));
  EXPECT_EQ(ReadBytes(path), bytes);  // left as it was
}

TEST(StoreRefusal, SqliteDatabaseOfAnotherApplication) {
  ScratchDir dir;
  const std::string path = dir.File("other.db");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE foo (x INTEGER); INSERT INTO foo VALUES (1);", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);

  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), path));
  EXPECT_TRUE(Contains(store.status().message(), "another application"));

  // Untouched: still only its own table.
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT count(*) FROM sqlite_schema", -1, &q, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(q, 0), 1);
  sqlite3_finalize(q);
  sqlite3_close(db);
}

TEST(StoreRefusal, DatabaseOfANewerSchema) {
  ScratchDir dir;
  const std::string path = dir.File("newer.db");
  {
    std::unique_ptr<Store> store = CreateStore(path, StoreConfig());
    ASSERT_TRUE(store);
    ASSERT_TRUE(Raw(*store).Exec("UPDATE schema_version SET version = " + std::to_string(kSchemaVersion + 1)).ok());
  }
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_TRUE(Contains(store.status().message(), path));
  EXPECT_TRUE(Contains(store.status().message(), "newer"));
  EXPECT_TRUE(Contains(store.status().message(), std::to_string(kSchemaVersion + 1)));
  // Who made it (what `chainlab status` then says instead of a summary).
  EXPECT_TRUE(Contains(store.status().message(), "by chainlab 9.9.9 with robot model " + std::string(kFingerprint)));
  auto read_only = Store::Open(path, Store::Access::kReadOnly);
  ASSERT_FALSE(read_only.ok());
  EXPECT_TRUE(Contains(read_only.status().message(), "by chainlab 9.9.9"));
}

TEST(StoreMigration, SchemaFiveDatabaseIsMigratedToOneVariantAndCentimetres) {
  ScratchDir dir;
  const std::string path = dir.File("v5.db");
  const CampaignConfig config = StoreConfig();
  std::string hash_before;
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
    hash_before = store->LineageHash().value();
    DowngradeToSchema5(*store);
  }
  {
    auto read_only = Store::Open(path, Store::Access::kReadOnly);  // read as it is, one variant
    ASSERT_TRUE(read_only.ok()) << read_only.status().message();
    EXPECT_EQ(read_only.value()->RecordedVariantFingerprints().value(),
              std::vector<std::string>{read_only.value()->ReadCampaign().value().model_fingerprint});
    EXPECT_FALSE(read_only.value()->TrialSummaries().value().empty());
  }
  auto store = Store::Open(path);
  ASSERT_TRUE(store.ok()) << store.status().message();
  EXPECT_EQ(Count(*store.value(), "SELECT version FROM schema_version"), kSchemaVersion);
  EXPECT_EQ(store.value()->LineageHash().value(), hash_before);
  EXPECT_EQ(Count(*store.value(), "SELECT count(*) FROM variants WHERE variant = 0 AND name = 'default' AND "
                                  "settings = '' AND model_fingerprint = (SELECT model_fingerprint FROM campaign)"),
            1);
  EXPECT_EQ(Count(*store.value(), "SELECT count(*) FROM runs WHERE variant <> 0"), 0);
  EXPECT_EQ(Count(*store.value(), "SELECT count(*) FROM run_state WHERE target_cm <> CAST(round(target_distance * "
                                  "100) AS INTEGER) OR initial_cm IS NULL"),
            0);
  EXPECT_EQ(store.value()->LoadRuns(config).value().size(), static_cast<std::size_t>(config.total_runs()));
}

TEST(StoreMigration, SchemaFourDatabaseIsMigratedAndItsWorkersHaveNothingUnconfirmedRecorded) {
  ScratchDir dir;
  const std::string path = dir.File("v4.db");
  const CampaignConfig config = StoreConfig();
  std::string hash_before;
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
    hash_before = store->LineageHash().value();
    DowngradeToSchema4(*store);
  }
  auto store = Store::Open(path);
  ASSERT_TRUE(store.ok()) << store.status().message();
  EXPECT_EQ(Count(*store.value(), "SELECT version FROM schema_version"), kSchemaVersion);
  EXPECT_EQ(store.value()->LineageHash().value(), hash_before);
  EXPECT_EQ(Count(*store.value(), "SELECT count(*) FROM unconfirmed_results"), 0);
  const WorkerSummary workers = store.value()->WorkerTotals().value();
  EXPECT_EQ(workers.self_confirmed, 0);
  EXPECT_EQ(workers.unconfirmed, 0);
}

TEST(StoreMigration, SchemaThreeDatabaseIsMigratedAndSaysItsNumericsWereNotRecorded) {
  ScratchDir dir;
  const std::string path = dir.File("v3.db");
  const CampaignConfig config = StoreConfig();
  std::string hash_before;
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
    hash_before = store->LineageHash().value();
    DowngradeToSchema3(*store);
  }
  {
    // Read-only, a schema-3 file is read as it is: no numerics fingerprint, no refusals, no waits.
    auto read_only = Store::Open(path, Store::Access::kReadOnly);
    ASSERT_TRUE(read_only.ok()) << read_only.status().message();
    auto record = read_only.value()->ReadCampaign();
    ASSERT_TRUE(record.ok()) << record.status().message();
    EXPECT_EQ(record.value().numerics_fingerprint, "");
    EXPECT_TRUE(read_only.value()->DoorRefusals().value().empty());
    EXPECT_FALSE(read_only.value()->LatestProgress().value().has_value());
  }
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  EXPECT_EQ(Count(*store, "SELECT version FROM schema_version"), kSchemaVersion);
  EXPECT_EQ(store->LineageHash().value(), hash_before);
  EXPECT_EQ(store->ReadCampaign().value().numerics_fingerprint, "");
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM campaign_changes"), 0);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM door_refusals"), 0);
}

TEST(StoreMigration, SchemaTwoDatabaseIsMigratedAndKeepsItsRows) {
  ScratchDir dir;
  const std::string path = dir.File("v2.db");
  const CampaignConfig config = StoreConfig();
  Driven driven;
  std::string hash_before;
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    driven = Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
    hash_before = store->LineageHash().value();
    DowngradeToSchema2(*store);
  }
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  EXPECT_EQ(Count(*store, "SELECT version FROM schema_version"), kSchemaVersion);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM master_progress"), 0);
  EXPECT_EQ(Count(*store, "SELECT total(speculative_dispatched) FROM runs"), 0);
  EXPECT_EQ(store->LineageHash().value(), hash_before);
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  ExpectSameRunState(runs.value()[1], driven.state);
  std::unique_ptr<Store> fresh = OpenStore(dir.File("fresh.db"));
  ASSERT_TRUE(fresh);
  for (const char* table : {"runs", "workers", "worker_rejections", "disagreements", "master_progress"}) {
    Database a = Raw(*store), b = Raw(*fresh);
    Statement qa = a.Prepare(std::string("SELECT group_concat(name) FROM pragma_table_info('") + table + "')");
    Statement qb = b.Prepare(std::string("SELECT group_concat(name) FROM pragma_table_info('") + table + "')");
    ASSERT_TRUE(qa.Step() && qb.Step());
    EXPECT_EQ(qa.Text(0), qb.Text(0)) << table;
  }
}

TEST(StoreMigration, SchemaOneDatabaseIsMigratedAndKeepsItsRows) {
  ScratchDir dir;
  const std::string path = dir.File("v1.db");
  const CampaignConfig config = StoreConfig();
  Driven driven;
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    driven = Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
    DowngradeToSchema1(*store);
  }
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  EXPECT_EQ(Count(*store, "SELECT version FROM schema_version"), kSchemaVersion);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM reevaluations"), 0);  // the history before is not known
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM lineage WHERE evaluation_ordinal IS NULL"),
            driven.state.lineage_length);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM successes WHERE evaluation_ordinal IS NULL"), 1);
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  ExpectSameRunState(runs.value()[1], driven.state);
  // The migrated file has the columns a new file has, in the same order.
  auto columns = [](Store& s, const std::string& table) {
    std::string names;
    Database raw = Raw(s);
    Statement q = raw.Prepare("SELECT name FROM pragma_table_info('" + table + "') ORDER BY cid");
    while (q.Step()) names += q.Text(0) + ",";
    return names;
  };
  std::unique_ptr<Store> fresh = OpenStore(dir.File("fresh.db"));
  ASSERT_TRUE(fresh);
  for (const char* table : {"lineage", "successes", "reevaluations"}) {
    EXPECT_EQ(columns(*store, table), columns(*fresh, table)) << table;
  }
  // And the campaign goes on: new rows get their evaluation ordinals.
  Drive(config, store.get(), 0, SucceedsAtThree, UpToSevenEvaluations);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM reevaluations WHERE run_id = 0"), 1);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM lineage WHERE run_id = 0 AND evaluation_ordinal IS NULL"), 0);
}

TEST(StoreMigration, ReadOnlyOpenReadsSchemaOneWithoutMigrating) {
  ScratchDir dir;
  const std::string path = dir.File("v1.db");
  const CampaignConfig config = StoreConfig();
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
    DowngradeToSchema1(*store);
  }
  const std::vector<std::uint8_t> before = ReadBytes(path);
  {
    auto store = Store::Open(path, Store::Access::kReadOnly);
    ASSERT_TRUE(store.ok()) << store.status().message();
    EXPECT_EQ(store.value()->schema_version(), 1);
    auto hash = store.value()->LineageHash();
    ASSERT_TRUE(hash.ok()) << hash.status().message();
    auto runs = store.value()->LoadRuns(config);
    ASSERT_TRUE(runs.ok()) << runs.status().message();
    EXPECT_EQ(runs.value()[1].successes, 1);
  }
  EXPECT_EQ(ReadBytes(path), before);  // not a byte written
}

TEST(StoreRefusal, ReadOnlyOpenCreatesNothing) {
  ScratchDir dir;
  const std::string missing = dir.File("missing.db");
  EXPECT_FALSE(Store::Open(missing, Store::Access::kReadOnly).ok());
  EXPECT_FALSE(std::filesystem::exists(missing));
  const std::string empty = dir.File("empty.db");
  WriteBytes(empty, {});
  auto store = Store::Open(empty, Store::Access::kReadOnly);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), "holds no campaign"));
  EXPECT_EQ(std::filesystem::file_size(empty), 0u);
}

TEST(StoreMigration, FailedMigrationLeavesTheFileUnchanged) {
  ScratchDir dir;
  const std::string path = dir.File("v1.db");
  {
    std::unique_ptr<Store> store = CreateStore(path, StoreConfig());
    ASSERT_TRUE(store);
    DowngradeToSchema1(*store);
    // A table in the way of the migration's CREATE TABLE.
    ASSERT_TRUE(Raw(*store).Exec("CREATE TABLE reevaluations (x INTEGER)").ok());
  }
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), path));
  EXPECT_TRUE(Contains(store.status().message(), "schema version 1"));
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* q = nullptr;
    ASSERT_EQ(
        sqlite3_prepare_v2(db,
                           "SELECT (SELECT version FROM schema_version), "
                           "(SELECT count(*) FROM pragma_table_info('lineage') WHERE name = 'evaluation_ordinal')",
                           -1, &q, nullptr),
        SQLITE_OK);
    ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
    EXPECT_EQ(sqlite3_column_int(q, 0), 1);
    EXPECT_EQ(sqlite3_column_int(q, 1), 0);  // the ALTER TABLE before the failure was rolled back
    sqlite3_finalize(q);
    sqlite3_close(db);
  }
}

TEST(StoreRefusal, SchemaVersionZeroIsRefused) {
  ScratchDir dir;
  const std::string path = dir.File("zero.db");
  {
    std::unique_ptr<Store> store = CreateStore(path, StoreConfig());
    ASSERT_TRUE(store);
    ASSERT_TRUE(Raw(*store).Exec("UPDATE schema_version SET version = 0").ok());
  }
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), path));
  EXPECT_TRUE(Contains(store.status().message(), "schema version 0"));
}

TEST(StoreRefusal, MissingDirectoryIsAnErrorNamingThePath) {
  const std::string path = "/nonexistent-chainlab-dir/x.db";
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), path));
}

}  // namespace
}  // namespace chainlab
