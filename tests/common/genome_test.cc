// Tests of common/genome.h: sizes, flat layout, gene groups, random genomes and validation (the
// text format: genome_format_test.cc).
#include "common/genome.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "common/morphology.h"
#include "common/rng.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;
using testing::Quadruped;
using testing::SameGenome;
using testing::ValidQuadruped;

// A genome of `shape` whose gene i holds the value i, so that an accessor's flat index can be read
// back from the value it returns.
Genome IndexGenome(GenomeShape shape) {
  Genome genome(shape);
  for (std::size_t i = 0; i < genome.size(); ++i) genome.genes()[i] = static_cast<double>(i);
  return genome;
}

// ---- sizes -------------------------------------------------------------------------------------

TEST(Genome, SizeIs209ForStandardQuadruped) {
  const GenomeShape shape = GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kStandard);
  EXPECT_EQ(shape.neurons, 11);
  EXPECT_EQ(shape.sensors, 6);
  EXPECT_EQ(shape.size(), 209u);  // 11 + 121 + 11 + 66
  EXPECT_EQ(Genome(shape).size(), 209u);
}

TEST(Genome, SizeIs345ForStandardHexapod) {
  const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard);
  EXPECT_EQ(shape.neurons, 15);
  EXPECT_EQ(shape.size(), 345u);  // 15 + 225 + 15 + 90
  EXPECT_EQ(Genome(shape).size(), 345u);
}

TEST(Genome, SizeIs180ForCompactQuadruped) {
  const GenomeShape shape = GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kCompact);
  EXPECT_EQ(shape.neurons, 10);
  EXPECT_EQ(shape.size(), 180u);  // 10 + 100 + 10 + 60
  EXPECT_EQ(Genome(shape).size(), 180u);
}

TEST(Genome, SizeIs308ForCompactHexapod) {
  const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kCompact);
  EXPECT_EQ(shape.neurons, 14);
  EXPECT_EQ(shape.size(), 308u);  // 14 + 196 + 14 + 84
  EXPECT_EQ(Genome(shape).size(), 308u);
}

TEST(Genome, NewGenomeIsAllZero) {
  const Genome genome(Quadruped());
  for (double gene : genome.genes()) EXPECT_EQ(gene, 0.0);
}

// ---- flat layout -------------------------------------------------------------------------------

TEST(Genome, TauIsAtIndexI) {
  const Genome genome = IndexGenome(Quadruped());
  for (int i = 0; i < 11; ++i) EXPECT_EQ(genome.tau(i), i) << "tau(" << i << ")";
}

TEST(Genome, WeightFromJToIIsAtNPlusJTimesNPlusI) {
  const int n = 11;
  const Genome genome = IndexGenome(Quadruped());
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(genome.w(j, i), n + j * n + i) << "w(" << j << ", " << i << ")";
    }
  }
  // The direction matters: w(0, 1) (from 0 to 1) is at N + 1, w(1, 0) at N + N.
  EXPECT_EQ(genome.w(0, 1), 12.0);
  EXPECT_EQ(genome.w(1, 0), 22.0);
}

TEST(Genome, ThetaIsAtNPlusNSquaredPlusI) {
  const int n = 11;
  const Genome genome = IndexGenome(Quadruped());
  for (int i = 0; i < n; ++i) EXPECT_EQ(genome.theta(i), n + n * n + i) << "theta(" << i << ")";
}

TEST(Genome, SensorWeightFromKToIIsAt2NPlusNSquaredPlusKTimesNPlusI) {
  const int n = 11;
  const Genome genome = IndexGenome(Quadruped());
  for (int k = 0; k < kSensorCount; ++k) {
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(genome.n(k, i), 2 * n + n * n + k * n + i) << "n(" << k << ", " << i << ")";
    }
  }
  EXPECT_EQ(genome.n(kSensorCount - 1, n - 1), 208.0);  // the last gene
}

TEST(Genome, MutableAccessorsWriteTheSameIndicesTheyRead) {
  const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kCompact);
  const int n = shape.neurons;
  Genome genome(shape);
  genome.tau(3) = 1.0;
  genome.w(2, 5) = 2.0;
  genome.theta(7) = 3.0;
  genome.n(4, 9) = 4.0;
  std::vector<double> expected(shape.size(), 0.0);
  expected[3] = 1.0;
  expected[n + 2 * n + 5] = 2.0;
  expected[n + n * n + 7] = 3.0;
  expected[2 * n + n * n + 4 * n + 9] = 4.0;
  EXPECT_EQ(genome.genes(), expected);
}

TEST(Genome, LayoutFollowsTheShapeNotAFixedNeuronCount) {
  const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard);
  const int n = 15;
  const Genome genome = IndexGenome(shape);
  EXPECT_EQ(genome.tau(14), 14.0);
  EXPECT_EQ(genome.w(0, 0), n);
  EXPECT_EQ(genome.w(14, 14), n + n * n - 1);
  EXPECT_EQ(genome.theta(0), n + n * n);
  EXPECT_EQ(genome.n(0, 0), 2 * n + n * n);
  EXPECT_EQ(genome.n(5, 14), 344.0);
}

TEST(Genome, GenomesAreEqualityComparable) {
  EXPECT_TRUE(std::equality_comparable<GenomeShape>);
  EXPECT_TRUE(std::equality_comparable<Genome>);
}

// ---- gene groups -------------------------------------------------------------------------------

TEST(Genome, GroupOfBoundariesForStandardQuadruped) {
  const GenomeShape shape = Quadruped();  // N = 11: tau [0, 11), w [11, 132), theta [132, 143), n [143, 209)
  EXPECT_EQ(shape.GroupOf(0), GeneGroup::kTau);
  EXPECT_EQ(shape.GroupOf(10), GeneGroup::kTau);
  EXPECT_EQ(shape.GroupOf(11), GeneGroup::kWeight);
  EXPECT_EQ(shape.GroupOf(131), GeneGroup::kWeight);
  EXPECT_EQ(shape.GroupOf(132), GeneGroup::kBias);
  EXPECT_EQ(shape.GroupOf(142), GeneGroup::kBias);
  EXPECT_EQ(shape.GroupOf(143), GeneGroup::kSensorWeight);
  EXPECT_EQ(shape.GroupOf(208), GeneGroup::kSensorWeight);
}

TEST(Genome, GroupOfCountsMatchTheLayoutForEveryShape) {
  for (Morphology m : {Morphology::kQuadruped, Morphology::kHexapod}) {
    for (NeuronLayout layout : {NeuronLayout::kStandard, NeuronLayout::kCompact}) {
      const GenomeShape shape = GenomeShape::For(m, layout);
      const int n = shape.neurons;
      std::array<int, kGeneGroupCount> counts{};
      GeneGroup previous = GeneGroup::kTau;
      for (std::size_t i = 0; i < shape.size(); ++i) {
        const GeneGroup group = shape.GroupOf(i);
        EXPECT_GE(static_cast<int>(group), static_cast<int>(previous)) << "groups out of order at " << i;
        previous = group;
        ++counts[static_cast<int>(group)];
      }
      EXPECT_EQ(counts[0], n);
      EXPECT_EQ(counts[1], n * n);
      EXPECT_EQ(counts[2], n);
      EXPECT_EQ(counts[3], kSensorCount * n);
    }
  }
}

TEST(Genome, GeneGroupNames) {
  EXPECT_EQ(GeneGroupName(GeneGroup::kTau), "tau");
  EXPECT_EQ(GeneGroupName(GeneGroup::kWeight), "w");
  EXPECT_EQ(GeneGroupName(GeneGroup::kBias), "theta");
  EXPECT_EQ(GeneGroupName(GeneGroup::kSensorWeight), "n");
}

TEST(Genome, PaperRangesAreThePapers) {
  const GeneRanges r = PaperRanges();
  EXPECT_EQ(r.of(GeneGroup::kTau).lo, 0.1);
  EXPECT_EQ(r.of(GeneGroup::kTau).hi, 0.5);
  EXPECT_EQ(r.of(GeneGroup::kWeight).lo, -16.0);
  EXPECT_EQ(r.of(GeneGroup::kWeight).hi, 16.0);
  EXPECT_EQ(r.of(GeneGroup::kBias).lo, -1.0);
  EXPECT_EQ(r.of(GeneGroup::kBias).hi, 1.0);
  EXPECT_EQ(r.of(GeneGroup::kSensorWeight).lo, -16.0);
  EXPECT_EQ(r.of(GeneGroup::kSensorWeight).hi, 16.0);
}

TEST(Genome, WideBiasRangesWidenOnlyTheta) {
  const GeneRanges paper = PaperRanges();
  const GeneRanges wide = WideBiasRanges();
  EXPECT_EQ(wide.of(GeneGroup::kBias).lo, -4.0);
  EXPECT_EQ(wide.of(GeneGroup::kBias).hi, 4.0);
  for (GeneGroup g : {GeneGroup::kTau, GeneGroup::kWeight, GeneGroup::kSensorWeight}) {
    EXPECT_EQ(wide.of(g).lo, paper.of(g).lo) << GeneGroupName(g);
    EXPECT_EQ(wide.of(g).hi, paper.of(g).hi) << GeneGroupName(g);
  }
}

TEST(Genome, RangesOfReturnsEachGroupsOwnField) {
  GeneRanges r;
  r.tau = {1, 2};
  r.weight = {3, 4};
  r.bias = {5, 6};
  r.sensor_weight = {7, 8};
  EXPECT_EQ(r.of(GeneGroup::kTau).lo, 1);
  EXPECT_EQ(r.of(GeneGroup::kWeight).lo, 3);
  EXPECT_EQ(r.of(GeneGroup::kBias).lo, 5);
  EXPECT_EQ(r.of(GeneGroup::kSensorWeight).lo, 7);
}

// ---- random genomes ----------------------------------------------------------------------------

TEST(Genome, RandomGenomeDrawsEveryGeneInsideItsGroupsRange) {
  for (const GeneRanges& ranges : {PaperRanges(), WideBiasRanges()}) {
    const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard);
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      Rng rng(seed);
      const Genome genome = RandomGenome(shape, ranges, rng);
      ASSERT_EQ(genome.size(), shape.size());
      EXPECT_EQ(genome.shape().neurons, shape.neurons);
      for (std::size_t i = 0; i < genome.size(); ++i) {
        const GeneRange& r = ranges.of(shape.GroupOf(i));
        EXPECT_GE(genome.genes()[i], r.lo) << "gene " << i;
        EXPECT_LT(genome.genes()[i], r.hi) << "gene " << i;
      }
      EXPECT_TRUE(ValidateGenome(genome, shape, ranges).ok()) << ValidateGenome(genome, shape, ranges).message();
    }
  }
}

TEST(Genome, RandomGenomeUsesEachGroupsOwnRange) {
  // Disjoint ranges: a gene drawn from the wrong group's range would fall outside its own.
  GeneRanges ranges;
  ranges.tau = {100, 101};
  ranges.weight = {200, 201};
  ranges.bias = {300, 301};
  ranges.sensor_weight = {400, 401};
  const GenomeShape shape = Quadruped();
  Rng rng(7);
  const Genome genome = RandomGenome(shape, ranges, rng);
  for (std::size_t i = 0; i < genome.size(); ++i) {
    const double base = 100.0 * (static_cast<int>(shape.GroupOf(i)) + 1);
    EXPECT_GE(genome.genes()[i], base) << "gene " << i;
    EXPECT_LT(genome.genes()[i], base + 1) << "gene " << i;
  }
}

TEST(Genome, RandomGenomeSpreadsOverTheWholeRange) {
  // 10 seeds x 121 weights: the extremes come close to the ends of [-16, 16].
  double lo = 0, hi = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    Rng rng(seed);
    const Genome genome = RandomGenome(Quadruped(), PaperRanges(), rng);
    for (int j = 0; j < 11; ++j) {
      for (int i = 0; i < 11; ++i) {
        lo = std::min(lo, genome.w(j, i));
        hi = std::max(hi, genome.w(j, i));
      }
    }
  }
  EXPECT_LT(lo, -15.0);
  EXPECT_GT(hi, 15.0);
}

TEST(Genome, RandomGenomeIsDeterministicForASeed) {
  Rng a(12345), b(12345);
  const Genome first = RandomGenome(Quadruped(), PaperRanges(), a);
  const Genome second = RandomGenome(Quadruped(), PaperRanges(), b);
  EXPECT_TRUE(SameGenome(first, second));
  EXPECT_EQ(a.Next(), b.Next());  // both generators advanced by the same number of draws

  Rng c(12346);
  EXPECT_FALSE(SameGenome(RandomGenome(Quadruped(), PaperRanges(), c), first));
}

TEST(Genome, RandomGenomeDrawsInFlatIndexOrderOneDrawPerGene) {
  const GenomeShape shape = Quadruped();
  const GeneRanges ranges = PaperRanges();
  Rng rng(99), reference(99);
  const Genome genome = RandomGenome(shape, ranges, rng);
  for (std::size_t i = 0; i < shape.size(); ++i) {
    const GeneRange& r = ranges.of(shape.GroupOf(i));
    EXPECT_EQ(genome.genes()[i], reference.Uniform(r.lo, r.hi)) << "gene " << i;
  }
  EXPECT_EQ(rng.Next(), reference.Next());
}

// ---- validation --------------------------------------------------------------------------------

TEST(Genome, ValidateAcceptsAValidGenome) {
  const Status status = ValidateGenome(ValidQuadruped(), Quadruped(), PaperRanges());
  EXPECT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(status.message().empty());
}

TEST(Genome, ValidateRefusesTheAllZeroGenomeOnTau) {
  const Status status = ValidateGenome(Genome(Quadruped()), Quadruped(), PaperRanges());
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), Status::Code::kInvalidArgument);
  EXPECT_TRUE(Contains(status.message(), "gene 0 (tau)"));
}

TEST(Genome, ValidateRefusesWrongSizeNamingBothCounts) {
  const GenomeShape hexapod = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard);
  const Status status = ValidateGenome(ValidQuadruped(), hexapod, PaperRanges());
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), Status::Code::kInvalidArgument);
  EXPECT_TRUE(Contains(status.message(), "209"));
  EXPECT_TRUE(Contains(status.message(), "345"));
}

TEST(Genome, ValidateRefusesOneGeneTooFew) {
  Genome genome = ValidQuadruped();
  genome.genes().pop_back();
  const Status status = ValidateGenome(genome, Quadruped(), PaperRanges());
  ASSERT_FALSE(status.ok());
  EXPECT_TRUE(Contains(status.message(), "208"));
  EXPECT_TRUE(Contains(status.message(), "209"));
}

TEST(Genome, ValidateRefusesNaNGeneNamingIndexAndGroup) {
  Genome genome = ValidQuadruped();
  genome.genes()[20] = std::numeric_limits<double>::quiet_NaN();  // w(0, 9)
  const Status status = ValidateGenome(genome, Quadruped(), PaperRanges());
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), Status::Code::kInvalidArgument);
  EXPECT_TRUE(Contains(status.message(), "gene 20 (w)"));
  EXPECT_TRUE(Contains(status.message(), "NaN"));
}

TEST(Genome, ValidateRefusesInfiniteGeneNamingIndexAndGroup) {
  for (double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    Genome genome = ValidQuadruped();
    genome.theta(0) = bad;  // gene 132
    const Status status = ValidateGenome(genome, Quadruped(), WideBiasRanges());
    ASSERT_FALSE(status.ok()) << bad;
    EXPECT_TRUE(Contains(status.message(), "gene 132 (theta)"));
    EXPECT_TRUE(Contains(status.message(), "infinite"));
  }
}

TEST(Genome, ValidateRefusesOutOfRangeGeneNamingIndexAndGroup) {
  {
    Genome genome = ValidQuadruped();
    genome.tau(0) = 0.05;
    const Status status = ValidateGenome(genome, Quadruped(), PaperRanges());
    ASSERT_FALSE(status.ok());
    EXPECT_TRUE(Contains(status.message(), "gene 0 (tau)"));
  }
  {
    Genome genome = ValidQuadruped();
    genome.n(5, 10) = 16.5;  // the last gene, 208
    const Status status = ValidateGenome(genome, Quadruped(), PaperRanges());
    ASSERT_FALSE(status.ok());
    EXPECT_TRUE(Contains(status.message(), "gene 208 (n)"));
  }
  {
    Genome genome = ValidQuadruped();
    genome.w(10, 10) = -17;  // the last weight, 131
    const Status status = ValidateGenome(genome, Quadruped(), PaperRanges());
    ASSERT_FALSE(status.ok());
    EXPECT_TRUE(Contains(status.message(), "gene 131 (w)"));
  }
}

TEST(Genome, ValidateNamesTheFirstBadGene) {
  Genome genome = ValidQuadruped();
  genome.genes()[150] = 100;
  genome.genes()[40] = 100;
  const Status status = ValidateGenome(genome, Quadruped(), PaperRanges());
  ASSERT_FALSE(status.ok());
  EXPECT_TRUE(Contains(status.message(), "gene 40 (w)"));
}

TEST(Genome, ValidateAcceptsBothEndsOfARange) {
  // Ranges are closed (docs/genome-format.md: tau in [0.1, 0.5], ...); RandomGenome can draw lo
  // itself. Just outside either end is refused.
  Genome genome = ValidQuadruped();
  genome.tau(0) = 0.1;
  genome.tau(1) = 0.5;
  genome.w(0, 0) = -16.0;
  genome.w(0, 1) = 16.0;
  genome.theta(0) = -1.0;
  genome.theta(1) = 1.0;
  genome.n(0, 0) = -16.0;
  genome.n(0, 1) = 16.0;
  const Status ends = ValidateGenome(genome, Quadruped(), PaperRanges());
  EXPECT_TRUE(ends.ok()) << ends.message();

  Genome below = genome;
  below.tau(0) = std::nextafter(0.1, 0.0);
  const Status low = ValidateGenome(below, Quadruped(), PaperRanges());
  ASSERT_FALSE(low.ok());
  EXPECT_TRUE(Contains(low.message(), "gene 0 (tau)"));

  Genome above = genome;
  above.theta(1) = std::nextafter(1.0, 2.0);  // gene 133
  const Status high = ValidateGenome(above, Quadruped(), PaperRanges());
  ASSERT_FALSE(high.ok());
  EXPECT_TRUE(Contains(high.message(), "gene 133 (theta)"));
}

TEST(Genome, WideBiasRangesAcceptThetaThreeWherePaperRangesRefuseIt) {
  Genome genome = ValidQuadruped();
  genome.theta(4) = 3.0;  // gene 136
  const Status wide = ValidateGenome(genome, Quadruped(), WideBiasRanges());
  EXPECT_TRUE(wide.ok()) << wide.message();
  const Status paper = ValidateGenome(genome, Quadruped(), PaperRanges());
  ASSERT_FALSE(paper.ok());
  EXPECT_TRUE(Contains(paper.message(), "gene 136 (theta)"));
  // Wide bias ranges still refuse theta beyond 4.
  genome.theta(4) = 4.5;
  EXPECT_FALSE(ValidateGenome(genome, Quadruped(), WideBiasRanges()).ok());
}

}  // namespace
}  // namespace chainlab
