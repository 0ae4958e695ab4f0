// Tests of store/integrity.h: quick_check finds a page overwritten with random bytes, Store::Open
// refuses the damaged file for writing without changing a byte of it (and reads it read-only), and
// the error names the migration backups beside it.
#include "store/integrity.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "store/schema.h"
#include "store/store.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;
using testing::ScratchDir;

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A chainlab database (the current schema, no campaign) whose lineage spans many pages.
void MakeDatabase(const std::string& path) {
  auto db = Database::Open(path, Database::Mode::kCreate);
  ASSERT_TRUE(db.ok()) << db.status().message();
  ASSERT_TRUE(CreateSchema(db.value()).ok());
  ASSERT_TRUE(db.value()
                  .Exec("WITH RECURSIVE n(i) AS (SELECT 0 UNION ALL SELECT i + 1 FROM n WHERE i < 399) "
                        "INSERT INTO lineage SELECT 0, i, i, 0.5, 0.01 * i, 1000, 0, 0, 0, 0, 100 * i, 0.1 * i, "
                        "randomblob(1672), i FROM n")
                  .ok());
  ASSERT_TRUE(db.value().Exec("PRAGMA wal_checkpoint(TRUNCATE)").ok());
}

// Page number and page size of a leaf page of lineage (not its root).
std::pair<std::int64_t, std::int64_t> LineageLeaf(const std::string& path) {
  auto db = Database::Open(path, Database::Mode::kReadOnly);
  Statement leaf = db.value().Prepare(
      "SELECT pageno FROM dbstat WHERE name = 'lineage' AND pagetype = 'leaf' ORDER BY pageno LIMIT 1 OFFSET 1");
  Statement size = db.value().Prepare("PRAGMA page_size");
  if (!leaf.ok() || !leaf.Step() || !size.ok() || !size.Step()) return {0, 0};
  return {leaf.Int(0), size.Int(0)};
}

void Overwrite(const std::string& path, std::int64_t page, std::int64_t page_size) {
  std::mt19937_64 random(7);
  std::string bytes(static_cast<std::size_t>(page_size), '\0');
  for (char& b : bytes) b = static_cast<char>(random() & 0xff);
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp((page - 1) * page_size);
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(file.good());
}

TEST(QuickCheck, AnIntactDatabaseSaysOk) {
  ScratchDir dir;
  const std::string path = dir.File("c.db");
  ASSERT_NO_FATAL_FAILURE(MakeDatabase(path));
  auto report = QuickCheckFile(path);
  ASSERT_TRUE(report.ok()) << report.status().message();
  EXPECT_TRUE(report.value().intact);
  EXPECT_EQ(report.value().lines, std::vector<std::string>{"ok"});
  EXPECT_TRUE(Store::Open(path).ok());
}

TEST(QuickCheck, APageOfRandomBytesIsDamageAndStoreOpenRefusesToWriteWithoutTouchingTheFile) {
  ScratchDir dir;
  const std::string path = dir.File("c.db");
  ASSERT_NO_FATAL_FAILURE(MakeDatabase(path));
  const auto [page, page_size] = LineageLeaf(path);
  ASSERT_GT(page, 1) << "dbstat found no second leaf of lineage";
  ASSERT_NO_FATAL_FAILURE(Overwrite(path, page, page_size));
  std::ofstream(path + ".schema-4.bak") << "older";
  std::ofstream(path + ".schema-5.bak") << "old";
  const std::string before = Bytes(path);

  auto report = QuickCheckFile(path);
  ASSERT_TRUE(report.ok()) << report.status().message();
  EXPECT_FALSE(report.value().intact);
  ASSERT_FALSE(report.value().lines.empty());
  EXPECT_LE(report.value().lines.size(), static_cast<std::size_t>(kQuickCheckLines) + 1);

  auto opened = Store::Open(path);
  ASSERT_FALSE(opened.ok());
  const std::string message = opened.status().message();
  EXPECT_TRUE(Contains(message, "database '" + path + "' is damaged (SQLite's quick_check: " +
                                    report.value().lines.front()));
  EXPECT_TRUE(Contains(message, "nothing was written to it"));
  EXPECT_TRUE(Contains(message, "chainlab backup"));
  // The newest migration backup first.
  EXPECT_TRUE(Contains(message, path + ".schema-5.bak, " + path + ".schema-4.bak"));
  EXPECT_EQ(Bytes(path), before);
  EXPECT_FALSE(std::filesystem::exists(path + "-wal") && std::filesystem::file_size(path + "-wal") > 0);
  // Read-only opens are not checked (status checks by itself): nothing stops a look at it.
  EXPECT_TRUE(Store::Open(path, Store::Access::kReadOnly).ok());
  EXPECT_EQ(Bytes(path), before);
}

TEST(QuickCheck, AFileThatIsNoDatabaseIsNotCalledDamaged) {
  ScratchDir dir;
  const std::string path = dir.File("notes.txt");
  std::ofstream(path) << "not a database\n";
  EXPECT_FALSE(HasSqliteHeader(path));
  auto report = QuickCheckFile(path);
  ASSERT_FALSE(report.ok());
  EXPECT_TRUE(Contains(report.status().message(), "not an SQLite database"));
  auto opened = Store::Open(path);
  ASSERT_FALSE(opened.ok());
  EXPECT_FALSE(Contains(opened.status().message(), "damaged"));
  EXPECT_FALSE(QuickCheckFile(dir.File("missing.db")).ok());
}

TEST(MigrationBackupsBeside, FindsOnlyThisFilesBackupsNewestFirst) {
  ScratchDir dir;
  const std::string path = dir.File("c.db");
  for (const char* name : {"c.db.schema-3.bak", "c.db.schema-12.bak", "c.db.schema-x.bak", "d.db.schema-5.bak",
                           "c.db.schema-.bak", "c.db.schema-5.bak.partial"}) {
    std::ofstream(dir.File(name)) << "x";
  }
  EXPECT_EQ(MigrationBackupsBeside(path),
            (std::vector<std::string>{dir.File("c.db.schema-12.bak"), dir.File("c.db.schema-3.bak")}));
}

}  // namespace
}  // namespace chainlab
