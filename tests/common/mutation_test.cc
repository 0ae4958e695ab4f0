// Tests of common/mutation.h: each gene is replaced with probability expected/P by a fresh uniform
// value from its group's range, and a pass that replaces nothing is repeated.
#include "common/mutation.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "common/genome.h"
#include "common/morphology.h"
#include "common/rng.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Quadruped;

Genome RandomParent(GenomeShape shape, std::uint64_t seed) {
  Rng rng(seed);
  return RandomGenome(shape, PaperRanges(), rng);
}

// A parent every gene of which lies outside every paper range, so that any replacement shows.
Genome SentinelParent(GenomeShape shape) { return Genome(shape, std::vector<double>(shape.size(), 1000.0)); }

// The mean number of replacements of one child: a pass replaces Binomial(P, p) genes, p = e / P,
// and passes that replace none are repeated, so the mean is e / (1 - (1 - p)^P).
double ExpectedMean(double expected, std::size_t size) {
  const double p = expected / static_cast<double>(size);
  return expected / (1.0 - std::pow(1.0 - p, static_cast<double>(size)));
}

// Genome::operator== is declared defaulted in genome.h but is implicitly deleted (GenomeShape has no
// operator==), so genomes are compared here field by field.
::testing::AssertionResult SameGenome(const Genome& a, const Genome& b) {
  if (a.shape().neurons != b.shape().neurons || a.shape().sensors != b.shape().sensors) {
    return ::testing::AssertionFailure() << "shapes differ: " << a.shape().neurons << "/" << a.shape().sensors << " vs "
                                         << b.shape().neurons << "/" << b.shape().sensors;
  }
  if (a.genes() != b.genes()) return ::testing::AssertionFailure() << "genes differ";
  return ::testing::AssertionSuccess();
}

int DifferingGenes(const Genome& a, const Genome& b) {
  int count = 0;
  for (std::size_t i = 0; i < a.size(); ++i) count += a.genes()[i] != b.genes()[i];
  return count;
}

TEST(Mutation, PaperExpectedReplacementsIsTen) { EXPECT_EQ(kPaperExpectedReplacements, 10.0); }

TEST(Mutation, MeanReplacementsIsAboutTenFor209Genes) {
  const Genome parent = RandomParent(Quadruped(), 1);
  ASSERT_EQ(parent.size(), 209u);
  Rng rng(2024);
  const int children = 10000;
  long long total = 0;
  for (int c = 0; c < children; ++c) total += Mutate(parent, PaperRanges(), kPaperExpectedReplacements, rng).total();
  const double mean = static_cast<double>(total) / children;
  EXPECT_NEAR(ExpectedMean(10.0, 209), 10.0005, 1e-3);
  // Standard error of the mean: about sqrt(10) / 100 = 0.03; the bound is five of them.
  EXPECT_NEAR(mean, ExpectedMean(10.0, 209), 0.15);
}

TEST(Mutation, MeanReplacementsIsAboutTenFor345Genes) {
  const Genome parent = RandomParent(GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard), 1);
  ASSERT_EQ(parent.size(), 345u);
  Rng rng(77);
  const int children = 10000;
  long long total = 0;
  for (int c = 0; c < children; ++c) total += Mutate(parent, PaperRanges(), 10.0, rng).total();
  EXPECT_NEAR(static_cast<double>(total) / children, ExpectedMean(10.0, 345), 0.15);
}

TEST(Mutation, ChildDiffersFromParentInExactlyTotalGenes) {
  const Genome parent = RandomParent(Quadruped(), 3);
  Rng rng(4);
  for (int c = 0; c < 2000; ++c) {
    const Mutation m = Mutate(parent, PaperRanges(), 10.0, rng);
    ASSERT_EQ(m.child.size(), parent.size());
    ASSERT_EQ(m.child.shape().neurons, parent.shape().neurons);
    // A replacement equal to the old value has probability ~2^-53 per gene: count them as errors.
    ASSERT_EQ(DifferingGenes(parent, m.child), m.total()) << "child " << c;
    ASSERT_GE(m.total(), 1) << "child " << c;
  }
}

TEST(Mutation, PerGroupCountsMatchTheIndicesThatDiffer) {
  const GenomeShape shape = Quadruped();
  const Genome parent = RandomParent(shape, 5);
  Rng rng(6);
  for (int c = 0; c < 2000; ++c) {
    const Mutation m = Mutate(parent, PaperRanges(), 10.0, rng);
    std::array<int, kGeneGroupCount> differing{};
    for (std::size_t i = 0; i < parent.size(); ++i) {
      if (parent.genes()[i] != m.child.genes()[i]) ++differing[static_cast<int>(shape.GroupOf(i))];
    }
    for (int g = 0; g < kGeneGroupCount; ++g) {
      ASSERT_EQ(m.replacements[g], differing[g])
          << "child " << c << " group " << GeneGroupName(static_cast<GeneGroup>(g));
    }
  }
}

TEST(Mutation, GroupsAreReplacedInProportionToTheirSize) {
  // Quadruped: 11 tau, 121 w, 11 theta, 66 n of 209.
  const GenomeShape shape = Quadruped();
  const Genome parent = RandomParent(shape, 8);
  Rng rng(9);
  std::array<long long, kGeneGroupCount> sums{};
  long long total = 0;
  for (int c = 0; c < 10000; ++c) {
    const Mutation m = Mutate(parent, PaperRanges(), 10.0, rng);
    for (int g = 0; g < kGeneGroupCount; ++g) sums[g] += m.replacements[g];
    total += m.total();
  }
  const std::array<double, kGeneGroupCount> share{11.0 / 209, 121.0 / 209, 11.0 / 209, 66.0 / 209};
  for (int g = 0; g < kGeneGroupCount; ++g) {
    EXPECT_NEAR(static_cast<double>(sums[g]) / total, share[g], 0.01) << GeneGroupName(static_cast<GeneGroup>(g));
  }
}

TEST(Mutation, EveryGeneIsReplacedAboutEquallyOften) {
  // 10,000 children x 10 / 209 per gene: about 478 replacements per index (sd about 21).
  const GenomeShape shape = Quadruped();
  const Genome parent = SentinelParent(shape);
  Rng rng(10);
  std::vector<int> replaced(shape.size(), 0);
  for (int c = 0; c < 10000; ++c) {
    const Mutation m = Mutate(parent, PaperRanges(), 10.0, rng);
    for (std::size_t i = 0; i < shape.size(); ++i) replaced[i] += m.child.genes()[i] != parent.genes()[i];
  }
  for (std::size_t i = 0; i < shape.size(); ++i) {
    EXPECT_GT(replaced[i], 350) << "gene " << i;
    EXPECT_LT(replaced[i], 610) << "gene " << i;
  }
}

TEST(Mutation, WithOneExpectedReplacementNoChildIsUnchanged) {
  const Genome parent = RandomParent(Quadruped(), 11);
  Rng rng(12);
  const int children = 10000;
  long long total = 0;
  int singles = 0;
  for (int c = 0; c < children; ++c) {
    const Mutation m = Mutate(parent, PaperRanges(), 1.0, rng);
    ASSERT_GE(m.total(), 1) << "child " << c;
    ASSERT_EQ(DifferingGenes(parent, m.child), m.total()) << "child " << c;
    total += m.total();
    singles += m.total() == 1;
  }
  // 1 / (1 - (1 - 1/209)^209) = 1.5798 (1 / (1 - e^-1) = 1.582 in the limit); sd of one child ~0.81.
  EXPECT_NEAR(ExpectedMean(1.0, 209), 1.5798, 1e-3);
  EXPECT_NEAR(static_cast<double>(total) / children, ExpectedMean(1.0, 209), 0.04);
  // P(exactly one | at least one) = P (p (1-p)^(P-1)) / (1 - (1-p)^P) = 0.5826 for P = 209.
  EXPECT_NEAR(static_cast<double>(singles) / children, 0.5826, 0.025);
}

TEST(Mutation, ReplacedGenesLieInTheirGroupsRange) {
  for (const GeneRanges& ranges : {PaperRanges(), WideBiasRanges()}) {
    const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kCompact);
    const Genome parent = SentinelParent(shape);
    Rng rng(13);
    for (int c = 0; c < 1000; ++c) {
      const Mutation m = Mutate(parent, ranges, 20.0, rng);
      for (std::size_t i = 0; i < shape.size(); ++i) {
        const double v = m.child.genes()[i];
        if (v == parent.genes()[i]) continue;
        const GeneRange& r = ranges.of(shape.GroupOf(i));
        ASSERT_GE(v, r.lo) << "child " << c << " gene " << i;
        ASSERT_LT(v, r.hi) << "child " << c << " gene " << i;
      }
    }
  }
}

TEST(Mutation, ReplacementsDrawFromTheGenesOwnGroupRange) {
  // Disjoint ranges: a gene replaced from another group's range would land outside its own.
  GeneRanges ranges;
  ranges.tau = {100, 101};
  ranges.weight = {200, 201};
  ranges.bias = {300, 301};
  ranges.sensor_weight = {400, 401};
  const GenomeShape shape = Quadruped();
  const Genome parent = SentinelParent(shape);
  Rng rng(14);
  for (int c = 0; c < 500; ++c) {
    const Mutation m = Mutate(parent, ranges, 10.0, rng);
    for (std::size_t i = 0; i < shape.size(); ++i) {
      const double v = m.child.genes()[i];
      if (v == parent.genes()[i]) continue;
      const double base = 100.0 * (static_cast<int>(shape.GroupOf(i)) + 1);
      ASSERT_GE(v, base) << "gene " << i;
      ASSERT_LT(v, base + 1) << "gene " << i;
    }
  }
}

TEST(Mutation, ExpectedEqualToSizeReplacesEveryGene) {
  const GenomeShape shape = Quadruped();
  const Genome parent = SentinelParent(shape);
  Rng rng(15);
  const Mutation m = Mutate(parent, PaperRanges(), static_cast<double>(shape.size()), rng);
  EXPECT_EQ(m.total(), 209);
  EXPECT_EQ(m.replacements[0], 11);
  EXPECT_EQ(m.replacements[1], 121);
  EXPECT_EQ(m.replacements[2], 11);
  EXPECT_EQ(m.replacements[3], 66);
  EXPECT_EQ(DifferingGenes(parent, m.child), 209);
}

TEST(Mutation, IsDeterministicForAGivenSeed) {
  const Genome parent = RandomParent(Quadruped(), 16);
  Rng a(17), b(17);
  for (int c = 0; c < 100; ++c) {
    const Mutation ma = Mutate(parent, PaperRanges(), 10.0, a);
    const Mutation mb = Mutate(parent, PaperRanges(), 10.0, b);
    ASSERT_TRUE(SameGenome(ma.child, mb.child)) << "child " << c;
    ASSERT_EQ(ma.replacements, mb.replacements) << "child " << c;
  }
  EXPECT_EQ(a.Next(), b.Next());

  Rng c(18);
  Rng d(17);
  EXPECT_FALSE(SameGenome(Mutate(parent, PaperRanges(), 10.0, c).child, Mutate(parent, PaperRanges(), 10.0, d).child));
}

TEST(Mutation, FollowsTheDocumentedDrawOrder) {
  // For each pass: one Uniform01 per gene, and one Uniform(lo, hi) right after each draw that
  // selects the gene (Uniform01 < e / P); passes repeat until one replaces something. Low e makes
  // empty passes (and so repeats) common.
  const GenomeShape shape = Quadruped();
  const GeneRanges ranges = WideBiasRanges();
  const Genome parent = RandomParent(shape, 19);
  const double expected = 0.5;
  const double p = expected / static_cast<double>(shape.size());
  Rng rng(20), reference(20);
  int repeated = 0;
  for (int c = 0; c < 300; ++c) {
    const Mutation m = Mutate(parent, ranges, expected, rng);
    Genome child = parent;
    std::array<int, kGeneGroupCount> counts{};
    int passes = 0;
    while (counts[0] + counts[1] + counts[2] + counts[3] == 0) {
      ++passes;
      for (std::size_t i = 0; i < shape.size(); ++i) {
        if (reference.Uniform01() >= p) continue;
        const GeneGroup group = shape.GroupOf(i);
        child.genes()[i] = reference.Uniform(ranges.of(group).lo, ranges.of(group).hi);
        ++counts[static_cast<int>(group)];
      }
    }
    repeated += passes > 1;
    ASSERT_TRUE(SameGenome(m.child, child)) << "child " << c;
    ASSERT_EQ(m.replacements, counts) << "child " << c;
  }
  EXPECT_GT(repeated, 50);  // (1 - p)^P = e^-0.5 = 0.61: most children needed a second pass
  EXPECT_EQ(rng.Next(), reference.Next());
}

}  // namespace
}  // namespace chainlab
