// Tests of common/csv.h: RFC 4180 quoting.
#include "common/csv.h"

#include <gtest/gtest.h>

namespace chainlab {
namespace {

TEST(Csv, QuotesOnlyWhatRfc4180Requires) {
  EXPECT_EQ(CsvField("plain text 1.5"), "plain text 1.5");
  EXPECT_EQ(CsvField(""), "");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(CsvField("cr\r"), "\"cr\r\"");
}

TEST(Csv, RecordJoinsWithCommasAndEndsInCrLf) {
  EXPECT_EQ(CsvRecord({"run_id", "name"}), "run_id,name\r\n");
  EXPECT_EQ(CsvRecord({"1", "a,b", ""}), "1,\"a,b\",\r\n");
  EXPECT_EQ(CsvRecord({}), "\r\n");
}

}  // namespace
}  // namespace chainlab
