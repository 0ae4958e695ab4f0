// Tests of store/lineage_hash.h: the hashed tables cover every column of the schema (hashed or
// excluded, never forgotten), and the hash moves with every hashed column and with no excluded one.
#include "store/lineage_hash.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "store/schema.h"
#include "store/sqlite_util.h"
#include "store/store.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::ScratchDir;

std::set<std::string> ColumnsOf(Database& db, std::string_view table) {
  std::set<std::string> columns;
  Statement q = db.Prepare("SELECT name FROM pragma_table_info('" + std::string(table) + "')");
  while (q.Step()) columns.insert(q.Text(0));
  return columns;
}

TEST(LineageHashTables, EveryColumnOfEveryHashedTableIsHashedOrExcluded) {
  ScratchDir dir;
  auto db = Database::Open(dir.File("schema.db"), Database::Mode::kCreate);
  ASSERT_TRUE(db.ok());
  ASSERT_TRUE(CreateSchema(db.value()).ok());
  for (const HashedTable& table : LineageHashTables()) {
    std::set<std::string> listed;
    for (const auto& column : table.columns) EXPECT_TRUE(listed.insert(std::string(column.name)).second) << column.name;
    for (std::string_view column : table.excluded) EXPECT_TRUE(listed.insert(std::string(column)).second) << column;
    EXPECT_EQ(listed, ColumnsOf(db.value(), table.table)) << table.table;
  }
}

// One row in each hashed table, then each column changed in turn on a copy.
class LineageHashColumns : public ::testing::Test {
 protected:
  void SetUp() override {
    auto db = Database::Open(dir_.File("base.db"), Database::Mode::kCreate);
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE(CreateSchema(db.value()).ok());
    ASSERT_TRUE(db.value()
                    .Exec(R"sql(
      INSERT INTO lineage VALUES (0, 0, 0, 0.5, 0.0, 100, 1, 2, 3, 4, 100, 0.1, x'0011', 0);
      INSERT INTO scaffold_events VALUES (0, 0, 'harden', 3, 0.0, 0.01, 100, 100, 1.9, 400, 0.4);
      INSERT INTO successes VALUES (0, 0, 0.0, 3, 100, 1.9, 42, 400, 0.4, x'2233', 3);
      INSERT INTO reevaluations VALUES (0, 4, 3, 0.01, 100, 1.5, 0, 500, 0.5);
    )sql")
                    .ok());
  }
  std::string HashAfter(const std::string& sql) {
    const std::string path = dir_.File("copy" + std::to_string(++copies_) + ".db");
    {
      auto db = Database::Open(dir_.File("base.db"), Database::Mode::kReadWrite);
      EXPECT_TRUE(db.ok());
      EXPECT_TRUE(db.value().Exec("VACUUM INTO '" + path + "'").ok());
    }
    if (!sql.empty()) {
      auto db = Database::Open(path, Database::Mode::kReadWrite);
      EXPECT_TRUE(db.ok());
      EXPECT_TRUE(db.value().Exec(sql).ok()) << sql;
    }
    auto store = Store::Open(path, Store::Access::kReadOnly);
    EXPECT_TRUE(store.ok()) << store.status().message();
    auto hash = store.value()->LineageHash();
    EXPECT_TRUE(hash.ok());
    return hash.value();
  }
  ScratchDir dir_;
  int copies_ = 0;
};

TEST_F(LineageHashColumns, EveryHashedColumnMovesTheHashAndNoExcludedOneDoes) {
  const std::string base = HashAfter("");
  EXPECT_EQ(HashAfter(""), base);
  for (const HashedTable& table : LineageHashTables()) {
    for (const auto& column : table.columns) {
      const std::string value = column.kind == HashedTable::Kind::kText   ? "'ease'"
                                : column.kind == HashedTable::Kind::kBlob ? "x'ff'"
                                                                          : std::string(column.name) + " + 7";
      EXPECT_NE(HashAfter("UPDATE " + std::string(table.table) + " SET " + std::string(column.name) + " = " + value),
                base)
          << table.table << "." << column.name;
    }
    for (std::string_view column : table.excluded) {
      EXPECT_EQ(HashAfter("UPDATE " + std::string(table.table) + " SET " + std::string(column) + " = 12345"), base)
          << table.table << "." << column;
    }
  }
}

}  // namespace
}  // namespace chainlab
