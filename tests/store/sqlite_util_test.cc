// Tests of store/sqlite_util.h: reading a row's columns by name (as the store's readers do), and a
// misspelt name, in a read or a bind, being an error rather than a silent 0. On an in-memory
// database.
#include "store/sqlite_util.h"

#include <gtest/gtest.h>

namespace chainlab {
namespace {

Database Memory() {
  auto db = Database::Open(":memory:", Database::Mode::kCreate);
  EXPECT_TRUE(db.ok()) << db.status().message();
  Database out = std::move(db).value();
  EXPECT_TRUE(out.Exec("CREATE TABLE t (id INTEGER, name TEXT, x REAL, b BLOB);"
                       "INSERT INTO t VALUES (7, 'seven', 0.5, x'0102'), (8, NULL, -1.25, NULL);")
                  .ok());
  return out;
}

TEST(StatementColumnByName, ReadsTheSameValuesAsByPositionInAnyOrder) {
  Database db = Memory();
  Statement q = db.Prepare("SELECT id, name, x, b, id * 2 AS twice FROM t ORDER BY id");
  ASSERT_TRUE(q.ok());
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Real("x"), 0.5);  // out of column order
  EXPECT_EQ(q.Int("id"), 7);
  EXPECT_EQ(q.Int("twice"), 14);  // an expression by its AS name
  EXPECT_EQ(q.Text("name"), "seven");
  EXPECT_EQ(q.Blob("b"), (std::vector<std::uint8_t>{1, 2}));
  EXPECT_EQ(q.Int("id"), q.Int(0));
  EXPECT_EQ(q.Text("name"), q.Text(1));
  EXPECT_FALSE(q.IsNull("name"));
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Int("id"), 8);
  EXPECT_TRUE(q.IsNull("name"));
  EXPECT_EQ(q.Text("name"), "");
  EXPECT_EQ(q.Real("x"), -1.25);
  EXPECT_FALSE(q.Step());
  EXPECT_TRUE(q.error().ok()) << q.error().message();
}

TEST(StatementColumnByName, AnUnknownNameReadsAsNullAndIsAnErrorThatEndsTheRows) {
  Database db = Memory();
  Statement q = db.Prepare("SELECT id, name FROM t ORDER BY id");
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Int("idd"), 0);
  EXPECT_TRUE(q.IsNull("idd"));
  EXPECT_EQ(q.Text("idd"), "");
  EXPECT_EQ(q.Int("id"), 7);  // the known names still read
  ASSERT_FALSE(q.error().ok());
  EXPECT_NE(q.error().message().find("no result column idd"), std::string::npos) << q.error().message();
  EXPECT_FALSE(q.Step());  // a second row exists, but the reader is told to stop
  EXPECT_FALSE(q.error().ok());
}

TEST(StatementBindByName, AnUnknownParameterIsTheNextStepsError) {
  Database db = Memory();
  Statement q = db.Prepare("SELECT id FROM t WHERE id = :id");
  q.Bind(":idd", 7);
  EXPECT_FALSE(q.Step());
  ASSERT_FALSE(q.error().ok());
  EXPECT_NE(q.error().message().find("no parameter :idd"), std::string::npos) << q.error().message();
}

}  // namespace
}  // namespace chainlab
