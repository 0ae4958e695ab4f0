// Tests of store/backup.h: a copy with SQLite's backup API that opens as the same campaign, the
// refusal to overwrite, a copy taken while another connection writes, and the backup Store::Open
// makes beside a database before it migrates its schema. Real SQLite files in a scratch folder.
#include "store/backup.h"

#include <filesystem>

#include "tests/store/store_test_util.h"

namespace chainlab {
namespace {

using namespace store_testing;

TEST(Backup, CopyOpensAsTheSameCampaignAndIsRefusedOverAnExistingFile) {
  ScratchDir dir;
  const std::string path = dir.File("a.db"), copy = dir.File("b.db");
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(path, config);
  ASSERT_TRUE(store);
  Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
  const std::string hash = store->LineageHash().value();
  ASSERT_TRUE(BackupDatabaseFile(path, copy, false).ok());
  EXPECT_FALSE(std::filesystem::exists(copy + "-wal"));  // one self-contained file
  {
    auto copied = Store::Open(copy, Store::Access::kReadOnly);
    ASSERT_TRUE(copied.ok()) << copied.status().message();
    EXPECT_EQ(copied.value()->LineageHash().value(), hash);
    EXPECT_EQ(Count(*copied.value(), "SELECT count(*) FROM lineage"), Count(*store, "SELECT count(*) FROM lineage"));
  }
  // An existing file is not overwritten without overwrite, and is left as it was.
  WriteBytes(dir.File("other"), {1, 2, 3});
  Status refused = BackupDatabaseFile(path, dir.File("other"), false);
  EXPECT_FALSE(refused.ok());
  EXPECT_TRUE(Contains(refused.message(), "exists"));
  EXPECT_EQ(ReadBytes(dir.File("other")), (std::vector<std::uint8_t>{1, 2, 3}));
  EXPECT_TRUE(BackupDatabaseFile(path, dir.File("other"), true).ok());
  auto replaced = Store::Open(dir.File("other"), Store::Access::kReadOnly);
  ASSERT_TRUE(replaced.ok()) << replaced.status().message();
  EXPECT_EQ(replaced.value()->LineageHash().value(), hash);
  // A missing source, and the source itself as the target, are errors; nothing is created.
  EXPECT_FALSE(BackupDatabaseFile(dir.File("missing.db"), dir.File("c.db"), false).ok());
  EXPECT_FALSE(std::filesystem::exists(dir.File("c.db")));
  EXPECT_FALSE(BackupDatabaseFile(path, path, true).ok());
  // No partial file is left behind.
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().string().find(".partial-"), std::string::npos) << entry.path();
  }
}

TEST(Backup, CopyOfADatabaseBeingWrittenHoldsACommittedState) {
  ScratchDir dir;
  const std::string path = dir.File("a.db");
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(path, config);
  ASSERT_TRUE(store);
  // Commits between the copies; each copy holds the lineage as committed when it was taken.
  for (int round = 0; round < 3; ++round) {
    Drive(config, store.get(), round, SucceedsAtThree, UpToSevenEvaluations);
    const std::string copy = dir.File("copy" + std::to_string(round) + ".db");
    ASSERT_TRUE(BackupDatabaseFile(path, copy, false).ok());
    auto copied = Store::Open(copy, Store::Access::kReadOnly);
    ASSERT_TRUE(copied.ok()) << copied.status().message();
    EXPECT_EQ(copied.value()->LineageHash().value(), store->LineageHash().value());
    EXPECT_EQ(Count(*copied.value(), "PRAGMA integrity_check"), 0);  // "ok" reads as 0
  }
}

TEST(Backup, MigrationBacksTheOldSchemaUpBesideTheDatabaseFirst) {
  ScratchDir dir;
  const std::string path = dir.File("v5.db");
  const CampaignConfig config = StoreConfig();
  std::string hash;
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
    hash = store->LineageHash().value();
    DowngradeToSchema5(*store);
  }
  const std::string backup = MigrationBackupPath(path, 5);
  EXPECT_EQ(backup, path + ".schema-5.bak");
  {
    auto read_only = Store::Open(path, Store::Access::kReadOnly);  // reads, never migrates: no backup
    ASSERT_TRUE(read_only.ok());
  }
  EXPECT_FALSE(std::filesystem::exists(backup));
  auto store = Store::Open(path);
  ASSERT_TRUE(store.ok()) << store.status().message();
  EXPECT_EQ(store.value()->schema_version(), kSchemaVersion);
  ASSERT_TRUE(std::filesystem::exists(backup));
  auto old = Store::Open(backup, Store::Access::kReadOnly);
  ASSERT_TRUE(old.ok()) << old.status().message();
  EXPECT_EQ(old.value()->schema_version(), 5);  // the file as it was before the migration
  EXPECT_EQ(old.value()->LineageHash().value(), hash);
  EXPECT_EQ(Count(*old.value(), "SELECT count(*) FROM sqlite_master WHERE name = 'variants'"), 0);
}

TEST(Backup, NoMigrationWithoutItsBackup) {
  ScratchDir dir;
  const std::string path = dir.File("v5.db");
  {
    std::unique_ptr<Store> store = CreateStore(path, StoreConfig());
    ASSERT_TRUE(store);
    DowngradeToSchema5(*store);
  }
  // A directory where the backup would go: no backup can be made, so no migration either.
  std::filesystem::create_directories(MigrationBackupPath(path, 5));
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), "without a backup")) << store.status().message();
  auto still = Store::Open(path, Store::Access::kReadOnly);
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(still.value()->schema_version(), 5);
  // Once the way is clear, the migration backs up and goes ahead.
  std::filesystem::remove_all(MigrationBackupPath(path, 5));
  auto migrated = Store::Open(path);
  ASSERT_TRUE(migrated.ok()) << migrated.status().message();
  EXPECT_EQ(migrated.value()->schema_version(), kSchemaVersion);
  EXPECT_TRUE(std::filesystem::is_regular_file(MigrationBackupPath(path, 5)));
}

}  // namespace
}  // namespace chainlab
