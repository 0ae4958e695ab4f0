// Tests of common/numerics_pin.h: which GLIBC_TUNABLES values pin glibc's libm choice, and how the mask
// is merged into tunables already set (kept, in order; the hwcaps entry extended, never duplicated).
// That a pinned process computes the bits of an older CPU is tested with real processes in
// tests/integration/numerics_test.cc.
#include "common/numerics_pin.h"

#include <gtest/gtest.h>

namespace chainlab {
namespace {

const std::string kMask = "-AVX2,-FMA,-FMA4,-AVX,-AVX2_Usable,-FMA_Usable,-FMA4_Usable,-AVX_Usable";

TEST(TunablesPinNumerics, UnsetOrEmptyOrPartialMasksDoNotPin) {
  EXPECT_FALSE(TunablesPinNumerics(std::nullopt));
  EXPECT_FALSE(TunablesPinNumerics(""));
  EXPECT_FALSE(TunablesPinNumerics("glibc.malloc.check=0"));
  // What the older-CPU command sets: not every name of ours (no FMA4), so not pinned.
  EXPECT_FALSE(TunablesPinNumerics("glibc.cpu.hwcaps=-AVX2_Usable,-FMA_Usable,-AVX2,-FMA,-AVX"));
  // A feature named in another tunable does not count.
  EXPECT_FALSE(TunablesPinNumerics("glibc.cpu.x86_foo=" + kMask));
}

TEST(TunablesPinNumerics, EveryFeatureMaskedPinsWhereverItStands) {
  EXPECT_TRUE(TunablesPinNumerics("glibc.cpu.hwcaps=" + kMask));
  EXPECT_TRUE(TunablesPinNumerics("glibc.malloc.check=0:glibc.cpu.hwcaps=-SSE4_2," + kMask + ":glibc.rtld.x=1"));
}

TEST(MergeNumericsTunables, AppendsAnEntryWhenThereIsNone) {
  EXPECT_EQ(MergeNumericsTunables(std::nullopt), "glibc.cpu.hwcaps=" + kMask);
  EXPECT_EQ(MergeNumericsTunables(""), "glibc.cpu.hwcaps=" + kMask);
  EXPECT_EQ(MergeNumericsTunables("glibc.malloc.check=0"), "glibc.malloc.check=0:glibc.cpu.hwcaps=" + kMask);
}

TEST(MergeNumericsTunables, ExtendsTheHwcapsEntryAndKeepsTheOthersInOrder) {
  EXPECT_EQ(MergeNumericsTunables("glibc.malloc.check=0:glibc.cpu.hwcaps=-AVX2,-SSE4_2:glibc.rtld.nns=2"),
            "glibc.malloc.check=0:glibc.cpu.hwcaps=-AVX2,-SSE4_2,-FMA,-FMA4,-AVX,-AVX2_Usable,-FMA_Usable,"
            "-FMA4_Usable,-AVX_Usable:glibc.rtld.nns=2");
}

TEST(MergeNumericsTunables, MergingTwiceChangesNothingAndPins) {
  const std::string once = MergeNumericsTunables("glibc.malloc.check=0");
  EXPECT_EQ(MergeNumericsTunables(once), once);
  EXPECT_TRUE(TunablesPinNumerics(once));
}

}  // namespace
}  // namespace chainlab
