// Tests of common/rng.h: SplitMix64, seed derivation and the explicit generator.
#include "common/rng.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <set>

namespace chainlab {
namespace {

constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ull;

TEST(Rng, SplitMix64OfZeroIsTheReferenceFirstOutput) {
  // The reference SplitMix64 (Vigna's splitmix64.c) seeded with 0: next() adds the golden gamma to
  // the state, then mixes; its first output is 0xE220A8397B1DCDAF.
  EXPECT_EQ(SplitMix64(0), 0xE220A8397B1DCDAFull);
}

TEST(Rng, SplitMix64OfGammaMultiplesIsTheReferenceSequence) {
  // The reference's k-th output mixes k * gamma, which is SplitMix64((k - 1) * gamma).
  EXPECT_EQ(SplitMix64(kGoldenGamma), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(SplitMix64(2 * kGoldenGamma), 0x06C45D188009454Full);
  EXPECT_EQ(SplitMix64(3 * kGoldenGamma), 0xF88BB8A8724C81ECull);
}

TEST(Rng, SplitMix64IsAPureFunctionThatSpreadsNeighbours) {
  EXPECT_EQ(SplitMix64(42), SplitMix64(42));
  std::set<std::uint64_t> seen;
  for (std::uint64_t x = 0; x < 1000; ++x) seen.insert(SplitMix64(x));
  EXPECT_EQ(seen.size(), 1000u);
}

TEST(Rng, DeriveSeedIsDeterministic) {
  EXPECT_EQ(DeriveSeed(7, 3, 100, SeedPurpose::kMutation), DeriveSeed(7, 3, 100, SeedPurpose::kMutation));
}

TEST(Rng, DeriveSeedChangesWhenAnyPartChangesByOne) {
  struct Base {
    std::uint64_t campaign, run, generation;
    SeedPurpose purpose;
  };
  const Base bases[] = {{0, 0, 0, SeedPurpose::kRandomGenome},
                        {1, 1, 1, SeedPurpose::kMutation},
                        {12345, 7, 4999, SeedPurpose::kEvaluation},
                        {~0ull, 99, 1000000, SeedPurpose::kMutation}};
  for (const Base& b : bases) {
    const std::uint64_t seed = DeriveSeed(b.campaign, b.run, b.generation, b.purpose);
    EXPECT_NE(DeriveSeed(b.campaign + 1, b.run, b.generation, b.purpose), seed) << "campaign " << b.campaign;
    EXPECT_NE(DeriveSeed(b.campaign, b.run + 1, b.generation, b.purpose), seed) << "run " << b.run;
    EXPECT_NE(DeriveSeed(b.campaign, b.run, b.generation + 1, b.purpose), seed) << "generation " << b.generation;
    const auto purpose = static_cast<std::uint64_t>(b.purpose);
    const SeedPurpose next = static_cast<SeedPurpose>(purpose == 3 ? 2 : purpose + 1);
    EXPECT_NE(DeriveSeed(b.campaign, b.run, b.generation, next), seed) << "purpose " << purpose;
  }
}

TEST(Rng, DeriveSeedGivesEachPurposeItsOwnStream) {
  const std::uint64_t genome = DeriveSeed(5, 2, 10, SeedPurpose::kRandomGenome);
  const std::uint64_t mutation = DeriveSeed(5, 2, 10, SeedPurpose::kMutation);
  const std::uint64_t evaluation = DeriveSeed(5, 2, 10, SeedPurpose::kEvaluation);
  EXPECT_NE(genome, mutation);
  EXPECT_NE(genome, evaluation);
  EXPECT_NE(mutation, evaluation);
}

TEST(Rng, DeriveSeedHasNoCollisionsOnASmallGrid) {
  // Includes swapped parts, e.g. (c, run 1, generation 2) against (c, run 2, generation 1).
  std::set<std::uint64_t> seen;
  int count = 0;
  for (std::uint64_t c = 0; c < 4; ++c) {
    for (std::uint64_t run = 0; run < 4; ++run) {
      for (std::uint64_t generation = 0; generation < 4; ++generation) {
        for (SeedPurpose p : {SeedPurpose::kRandomGenome, SeedPurpose::kMutation, SeedPurpose::kEvaluation}) {
          seen.insert(DeriveSeed(c, run, generation, p));
          ++count;
        }
      }
    }
  }
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(count));
}

TEST(Rng, SeedPurposeValuesAreFixed) {
  // They enter the seed chain, so changing them would change every campaign's draws.
  EXPECT_EQ(static_cast<std::uint64_t>(SeedPurpose::kRandomGenome), 1u);
  EXPECT_EQ(static_cast<std::uint64_t>(SeedPurpose::kMutation), 2u);
  EXPECT_EQ(static_cast<std::uint64_t>(SeedPurpose::kEvaluation), 3u);
}

TEST(Rng, EngineIsStdMt19937_64) {
  // The standard fixes the 10000th output of a default-constructed mt19937_64 (seed 5489).
  Rng rng(5489);
  std::uint64_t value = 0;
  for (int i = 0; i < 10000; ++i) value = rng.Next();
  EXPECT_EQ(value, 9981545732273789042ull);

  Rng seeded(0xDEADBEEF);
  std::mt19937_64 reference(0xDEADBEEF);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(seeded.Next(), reference()) << "draw " << i;
}

TEST(Rng, SameSeedGivesTheSameSequence) {
  Rng a(31337), b(31337);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(a.Uniform01(), b.Uniform01()) << "draw " << i;
    ASSERT_EQ(a.Uniform(-3, 5), b.Uniform(-3, 5)) << "draw " << i;
    ASSERT_EQ(a.Next(), b.Next()) << "draw " << i;
  }
}

TEST(Rng, DifferentSeedsGiveDifferentSequences) {
  Rng a(1), b(2);
  int equal = 0;
  for (int i = 0; i < 100; ++i) equal += a.Next() == b.Next();
  EXPECT_EQ(equal, 0);
}

TEST(Rng, Uniform01IsTheTop53BitsOfOneDraw) {
  Rng rng(8), raw(8);
  for (int i = 0; i < 1000; ++i) {
    const double expected = static_cast<double>(raw.Next() >> 11) / 9007199254740992.0;  // 2^53
    ASSERT_EQ(rng.Uniform01(), expected) << "draw " << i;
  }
}

TEST(Rng, Uniform01IsInZeroOneAndHasMeanOneHalf) {
  Rng rng(2718);
  const int draws = 100000;
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < draws; ++i) {
    const double u = rng.Uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum_sq += u * u;
  }
  const double mean = sum / draws;
  // Standard error sqrt(1/12 / 1e5) = 0.0009; the bounds are about five of them.
  EXPECT_NEAR(mean, 0.5, 0.005);
  EXPECT_NEAR(sum_sq / draws - mean * mean, 1.0 / 12.0, 0.003);
}

TEST(Rng, Uniform01FillsTenBinsEvenly) {
  Rng rng(99);
  int bins[10] = {};
  const int draws = 100000;
  for (int i = 0; i < draws; ++i) ++bins[static_cast<int>(rng.Uniform01() * 10)];
  for (int b = 0; b < 10; ++b) EXPECT_NEAR(bins[b], draws / 10, 500) << "bin " << b;  // sd ~95
}

TEST(Rng, UniformIsLoPlusSpanTimesUniform01) {
  Rng rng(55), twin(55);
  for (int i = 0; i < 1000; ++i) {
    const double u = twin.Uniform01();
    const double v = rng.Uniform(-16.0, 16.0);
    ASSERT_EQ(v, -16.0 + 32.0 * u) << "draw " << i;
    ASSERT_GE(v, -16.0);
    ASSERT_LT(v, 16.0);
  }
}

TEST(Rng, UniformWithEqualBoundsReturnsTheBound) {
  Rng rng(3);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(rng.Uniform(0.25, 0.25), 0.25);
}

}  // namespace
}  // namespace chainlab
