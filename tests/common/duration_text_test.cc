// Tests of common/duration_text.h: durations in units a person reads.
#include "common/duration_text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace chainlab {
namespace {

TEST(FormatDuration, TwoLargestUnits) {
  EXPECT_EQ(FormatDuration(0), "0 s");
  EXPECT_EQ(FormatDuration(0.9), "0 s");
  EXPECT_EQ(FormatDuration(35), "35 s");
  EXPECT_EQ(FormatDuration(59.99), "59 s");
  EXPECT_EQ(FormatDuration(60), "1 min");
  EXPECT_EQ(FormatDuration(291), "4 min 51 s");
  EXPECT_EQ(FormatDuration(3600), "1 h");
  EXPECT_EQ(FormatDuration(4 * 3600 + 12 * 60 + 59), "4 h 12 min");  // seconds dropped, not rounded
  EXPECT_EQ(FormatDuration(86400), "1 d");
  EXPECT_EQ(FormatDuration(86400 + 59), "1 d");  // the third unit is never shown
  // The `paper` preset on one core: the master printed "ETA 867097m18s".
  EXPECT_EQ(FormatDuration(867097.0 * 60 + 18), "602 d 3 h");
}

TEST(FormatDuration, UnknownForNegativeOrNonFinite) {
  EXPECT_EQ(FormatDuration(-1), "unknown");
  EXPECT_EQ(FormatDuration(std::nan("")), "unknown");
  EXPECT_EQ(FormatDuration(std::numeric_limits<double>::infinity()), "unknown");
  EXPECT_EQ(FormatDuration(1e30), "unknown");
}

TEST(ParseDuration, SecondsAloneOrNumbersWithUnits) {
  EXPECT_DOUBLE_EQ(ParseDuration("90").value(), 90);
  EXPECT_DOUBLE_EQ(ParseDuration("2.5").value(), 2.5);
  EXPECT_DOUBLE_EQ(ParseDuration("30s").value(), 30);
  EXPECT_DOUBLE_EQ(ParseDuration("10m").value(), 600);
  EXPECT_DOUBLE_EQ(ParseDuration("10min").value(), 600);
  EXPECT_DOUBLE_EQ(ParseDuration("2h").value(), 7200);
  EXPECT_DOUBLE_EQ(ParseDuration("1d").value(), 86400);
  EXPECT_DOUBLE_EQ(ParseDuration("1h30m").value(), 5400);
  EXPECT_DOUBLE_EQ(ParseDuration("1h30m15s").value(), 5415);
}

TEST(ParseDuration, AnythingElseIsAnErrorQuotingTheText) {
  for (const char* text : {"", "0", "0s", "-5", "m", "10x", "1h30", "ten", "1e400", "1 h", "nan"}) {
    auto parsed = ParseDuration(text);
    ASSERT_FALSE(parsed.ok()) << text;
    EXPECT_NE(parsed.status().message().find(std::string("'") + text + "'"), std::string::npos)
        << parsed.status().message();
  }
}

}  // namespace
}  // namespace chainlab
