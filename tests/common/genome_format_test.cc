// Tests of common/genome.h's text format: FormatGenome, ParseGenome and ReadGenomeFile (round
// trips bit for bit, comments and layout, and errors naming the line, the token and the path).
#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "common/genome.h"
#include "common/morphology.h"
#include "common/rng.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;
using testing::Quadruped;
using testing::SameGenome;
using testing::ScratchDir;
using testing::ValidQuadruped;

TEST(Genome, FormatParseRoundTripIsBitIdentical) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    Rng rng(seed);
    const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard);
    const Genome genome = RandomGenome(shape, WideBiasRanges(), rng);
    const Result<Genome> parsed = ParseGenome(FormatGenome(genome, "seed " + std::to_string(seed)), shape);
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    ASSERT_EQ(parsed.value().size(), genome.size());
    for (std::size_t i = 0; i < genome.size(); ++i) {
      EXPECT_EQ(parsed.value().genes()[i], genome.genes()[i]) << "gene " << i;
    }
    EXPECT_TRUE(SameGenome(parsed.value(), genome));
  }
}

TEST(Genome, FormatParseRoundTripKeepsAwkwardValuesBitForBit) {
  // Ranges are not checked by the text format, so any finite double must survive.
  const GenomeShape shape{1, 1};  // 1 + 1 + 1 + 1 = 4 genes
  ASSERT_EQ(shape.size(), 4u);
  const std::vector<std::vector<double>> cases = {
      {1.0 / 3.0, -2.0 / 3.0, 0.1, 1e-300},
      {std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max(),
       std::numeric_limits<double>::lowest(), std::numeric_limits<double>::min()},
      {-0.0, std::nextafter(1.0, 2.0), std::nextafter(0.1, 0.0), 123456789.12345678},
  };
  for (const std::vector<double>& genes : cases) {
    const Genome genome(shape, genes);
    const Result<Genome> parsed = ParseGenome(FormatGenome(genome, ""), shape);
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    for (std::size_t i = 0; i < genes.size(); ++i) {
      EXPECT_EQ(parsed.value().genes()[i], genes[i]) << "gene " << i;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(parsed.value().genes()[i]), std::bit_cast<std::uint64_t>(genes[i]))
          << "gene " << i;
    }
  }
}

TEST(Genome, FormatWritesTheCommentAsACommentLine) {
  const Genome genome = ValidQuadruped();
  const std::string text = FormatGenome(genome, "parent of run 7");
  EXPECT_TRUE(Contains(text, "# parent of run 7\n"));
  EXPECT_EQ(text[0], '#');
}

TEST(Genome, ParseIgnoresCommentsBlankLinesAndLayout) {
  const GenomeShape shape{1, 2};  // 1 + 1 + 1 + 2 = 5 genes
  const std::string text =
      "# a header comment\n"
      "\n"
      "0.25   # tau, with a trailing comment\n"
      "  -3.5\t1e1 # w and theta on one line; 99 here is commented out\n"
      "#  7 8 9   (a commented-out line of numbers)\n"
      "\t+2 -0.125";  // no final newline
  const Result<Genome> parsed = ParseGenome(text, shape);
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_EQ(parsed.value().genes(), (std::vector<double>{0.25, -3.5, 10.0, 2.0, -0.125}));
  EXPECT_EQ(parsed.value().shape().neurons, 1);
  EXPECT_EQ(parsed.value().shape().sensors, 2);
}

TEST(Genome, ParseAcceptsCommentRightAfterANumber) {
  const GenomeShape shape{1, 1};
  const Result<Genome> parsed = ParseGenome("1#one\n2# two\n3\n4#", shape);
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_EQ(parsed.value().genes(), (std::vector<double>{1, 2, 3, 4}));
}

TEST(Genome, ParseRefusesANonNumberTokenNamingLineAndToken) {
  const GenomeShape shape{1, 1};
  // Lines count from 1 and include comment and blank lines: the bad token is on line 5.
  const Result<Genome> parsed = ParseGenome("# header\n\n1 2\n   # comment\n3 abc\n4\n", shape);
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().code(), Status::Code::kInvalidArgument);
  EXPECT_TRUE(Contains(parsed.status().message(), "line 5"));
  EXPECT_TRUE(Contains(parsed.status().message(), "abc"));
}

TEST(Genome, ParseRefusesATokenWithTrailingGarbage) {
  const GenomeShape shape{1, 1};
  const Result<Genome> parsed = ParseGenome("1\n2\n3\n4.0x\n", shape);
  ASSERT_FALSE(parsed.ok());
  EXPECT_TRUE(Contains(parsed.status().message(), "line 4"));
  EXPECT_TRUE(Contains(parsed.status().message(), "4.0x"));
}

TEST(Genome, ParseRefusesWrongCountNamingBothCounts) {
  const GenomeShape shape = Quadruped();
  Genome genome = ValidQuadruped();
  genome.genes().pop_back();
  const Genome short_genome(GenomeShape{11, 6}, genome.genes());
  const Result<Genome> too_few = ParseGenome(FormatGenome(short_genome, ""), shape);
  ASSERT_FALSE(too_few.ok());
  EXPECT_EQ(too_few.status().code(), Status::Code::kInvalidArgument);
  EXPECT_TRUE(Contains(too_few.status().message(), "208"));
  EXPECT_TRUE(Contains(too_few.status().message(), "209"));

  const Result<Genome> too_many = ParseGenome(FormatGenome(ValidQuadruped(), "") + "0.5\n", shape);
  ASSERT_FALSE(too_many.ok());
  EXPECT_TRUE(Contains(too_many.status().message(), "210"));
  EXPECT_TRUE(Contains(too_many.status().message(), "209"));

  const Result<Genome> empty = ParseGenome("# nothing but a comment\n", shape);
  ASSERT_FALSE(empty.ok());
  EXPECT_TRUE(Contains(empty.status().message(), "209"));
}

TEST(Genome, ParseDoesNotCheckRanges) {
  const GenomeShape shape{1, 1};
  const Result<Genome> parsed = ParseGenome("0\n1000\n-1000\n17\n", shape);
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_FALSE(ValidateGenome(parsed.value(), shape, PaperRanges()).ok());
}

TEST(Genome, ReadGenomeFileReadsWhatFormatWrote) {
  const ScratchDir scratch;
  const std::filesystem::path& dir = scratch.path();
  const std::string path = (dir / "parent.genome").string();
  const Genome genome = ValidQuadruped(11);
  {
    std::ofstream out(path);
    out << FormatGenome(genome, "written by genome_test");
  }
  const Result<Genome> read = ReadGenomeFile(path, Quadruped());
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_TRUE(SameGenome(read.value(), genome));
}

TEST(Genome, ReadGenomeFileOnMissingPathNamesThePath) {
  const ScratchDir scratch;
  const std::filesystem::path& dir = scratch.path();
  const std::string path = (dir / "no-such.genome").string();
  const Result<Genome> read = ReadGenomeFile(path, Quadruped());
  ASSERT_FALSE(read.ok());
  EXPECT_TRUE(Contains(read.status().message(), path));
  EXPECT_TRUE(Contains(read.status().message(), std::strerror(ENOENT)));  // the reason
}

TEST(Genome, ReadGenomeFileOnADirectoryIsAnErrorNamingThePath) {
  const ScratchDir scratch;
  const std::filesystem::path& dir = scratch.path();
  const Result<Genome> read = ReadGenomeFile(dir.string(), Quadruped());
  ASSERT_FALSE(read.ok());
  EXPECT_TRUE(Contains(read.status().message(), dir.string()));
}

TEST(Genome, ReadGenomeFileOnADirectoryGivesTheReason) {
  const ScratchDir scratch;
  const std::filesystem::path& dir = scratch.path();
  const Result<Genome> read = ReadGenomeFile(dir.string(), Quadruped());
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), Status::Code::kIoError);
  EXPECT_TRUE(Contains(read.status().message(), std::strerror(EISDIR)));
}

TEST(Genome, ReadGenomeFileWithABadTokenNamesPathAndLine) {
  const ScratchDir scratch;
  const std::filesystem::path& dir = scratch.path();
  const std::string path = (dir / "bad.genome").string();
  {
    std::ofstream out(path);
    out << "# header\n0.2\nseven\n";
  }
  const Result<Genome> read = ReadGenomeFile(path, GenomeShape{1, 1});
  ASSERT_FALSE(read.ok());
  EXPECT_TRUE(Contains(read.status().message(), path));
  EXPECT_TRUE(Contains(read.status().message(), "line 3"));
  EXPECT_TRUE(Contains(read.status().message(), "seven"));
}

}  // namespace
}  // namespace chainlab
