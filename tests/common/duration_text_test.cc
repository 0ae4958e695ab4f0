// Tests of common/duration_text.h: durations in units a person reads.
#include "common/duration_text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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

}  // namespace
}  // namespace chainlab
