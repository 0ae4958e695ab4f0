// Tests of common/morphology.h: leg, motor and neuron counts, and the names of the enums.
#include "common/morphology.h"

#include <gtest/gtest.h>

#include <string>

namespace chainlab {
namespace {

::testing::AssertionResult HasSubstr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

TEST(Morphology, ConstantsAreThePapers) {
  EXPECT_EQ(kSensorCount, 6);
  EXPECT_EQ(kClawMotorCount, 5);
  EXPECT_EQ(kMotorsPerLeg, 2);
}

TEST(Morphology, QuadrupedHasFourLegsAndHexapodSix) {
  EXPECT_EQ(LegCount(Morphology::kQuadruped), 4);
  EXPECT_EQ(LegCount(Morphology::kHexapod), 6);
}

TEST(Morphology, MotorCountIs13ForQuadrupedAnd17ForHexapod) {
  EXPECT_EQ(MotorCount(Morphology::kQuadruped), 13);  // 4 * 2 + 5
  EXPECT_EQ(MotorCount(Morphology::kHexapod), 17);    // 6 * 2 + 5
}

TEST(Morphology, NeuronCountIs11And15Standard10And14Compact) {
  EXPECT_EQ(NeuronCount(Morphology::kQuadruped, NeuronLayout::kStandard), 11);  // 8 + base + arms + tips
  EXPECT_EQ(NeuronCount(Morphology::kHexapod, NeuronLayout::kStandard), 15);    // 12 + 3
  EXPECT_EQ(NeuronCount(Morphology::kQuadruped, NeuronLayout::kCompact), 10);   // 8 + base + grip
  EXPECT_EQ(NeuronCount(Morphology::kHexapod, NeuronLayout::kCompact), 14);     // 12 + 2
}

TEST(Morphology, CountsAreCompileTimeConstants) {
  // constexpr variables only compile if the counts are constant expressions; the values are
  // checked at run time so that a wrong count fails this test rather than the whole build.
  constexpr int legs = LegCount(Morphology::kHexapod);
  constexpr int motors = MotorCount(Morphology::kQuadruped);
  constexpr int neurons = NeuronCount(Morphology::kHexapod, NeuronLayout::kCompact);
  EXPECT_EQ(legs, 6);
  EXPECT_EQ(motors, 13);
  EXPECT_EQ(neurons, 14);
}

TEST(Morphology, NamesArePrinted) {
  EXPECT_EQ(MorphologyName(Morphology::kQuadruped), "quadruped");
  EXPECT_EQ(MorphologyName(Morphology::kHexapod), "hexapod");
  EXPECT_EQ(NeuronLayoutName(NeuronLayout::kStandard), "standard");
  EXPECT_EQ(NeuronLayoutName(NeuronLayout::kCompact), "compact");
}

TEST(Morphology, ParseMorphologyRoundTripsName) {
  for (Morphology m : {Morphology::kQuadruped, Morphology::kHexapod}) {
    const Result<Morphology> parsed = ParseMorphology(MorphologyName(m));
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    EXPECT_EQ(parsed.value(), m);
  }
}

TEST(Morphology, ParseNeuronLayoutRoundTripsName) {
  for (NeuronLayout layout : {NeuronLayout::kStandard, NeuronLayout::kCompact}) {
    const Result<NeuronLayout> parsed = ParseNeuronLayout(NeuronLayoutName(layout));
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    EXPECT_EQ(parsed.value(), layout);
  }
}

TEST(Morphology, ParseMorphologyRefusesAnUnknownNameNamingIt) {
  for (const char* bad : {"octopod", "Quadruped", "", "hexapod ", "hexapods", "quad", "standard"}) {
    const Result<Morphology> parsed = ParseMorphology(bad);
    ASSERT_FALSE(parsed.ok()) << "'" << bad << "'";
    EXPECT_EQ(parsed.status().code(), Status::Code::kInvalidArgument);
    std::string quoted = "'";
    quoted += bad;
    quoted += "'";
    EXPECT_TRUE(HasSubstr(parsed.status().message(), quoted));
  }
}

TEST(Morphology, ParseNeuronLayoutRefusesAnUnknownNameNamingIt) {
  for (const char* bad : {"grip", "Compact", "", "compacted", "comp", "standard ", "quadruped"}) {
    const Result<NeuronLayout> parsed = ParseNeuronLayout(bad);
    ASSERT_FALSE(parsed.ok()) << "'" << bad << "'";
    EXPECT_EQ(parsed.status().code(), Status::Code::kInvalidArgument);
    std::string quoted = "'";
    quoted += bad;
    quoted += "'";
    EXPECT_TRUE(HasSubstr(parsed.status().message(), quoted));
  }
}

}  // namespace
}  // namespace chainlab
