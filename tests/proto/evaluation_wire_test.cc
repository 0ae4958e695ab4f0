// Tests of proto/evaluation_wire.h: the evaluation messages and the checks a worker applies to
// them, both ways bit for bit.
#include "proto/evaluation_wire.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/genome.h"
#include "common/rng.h"
#include "tests/proto/wire_items.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;
using testing::QuadrupedItem;
using testing::QuadrupedShape;
using testing::RandomQuadruped;
using testing::SameGenome;

TEST(WireEvaluationItem, GenomeOfTheWrongSizeIsNamed) {
  auto input = FromWire(QuadrupedItem(208));
  ASSERT_FALSE(input.ok());
  EXPECT_TRUE(Contains(input.status().message(), "208"));
  EXPECT_TRUE(Contains(input.status().message(), "209"));
  EXPECT_TRUE(Contains(input.status().message(), "17"));  // the evaluation id
  EXPECT_FALSE(FromWire(QuadrupedItem(210)).ok());
  EXPECT_FALSE(FromWire(QuadrupedItem(0)).ok());
  EXPECT_TRUE(FromWire(QuadrupedItem(209)).ok());
}

TEST(WireEvaluationItem, TheModelsOpenChoicesTravelAndAreRequired) {
  EvaluationInput input;
  input.genome = RandomQuadruped(3);
  input.model.back_sensor_x = 0.9;
  input.model.still_window_steps = 80;
  input.model.fitness_form = FitnessForm::kEqn3;
  wire::EvaluationItem item;
  ToWire(input, 5, 6, &item);
  auto back = FromWire(item);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back.value().model, input.model);
  item.clear_model();
  auto missing = FromWire(item);
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(Contains(missing.status().message(), "no model parameters")) << missing.status().message();
  item.mutable_model()->set_still_window_steps(0);
  EXPECT_FALSE(FromWire(item).ok()) << "an early-stop window of 0";
}

TEST(WireEvaluationItem, HexapodGenomeSizeDependsOnTheLayout) {
  wire::EvaluationItem item = QuadrupedItem(308);
  item.set_morphology(wire::HEXAPOD);
  EXPECT_FALSE(FromWire(item).ok());  // standard: 345
  item.mutable_rules()->set_layout(wire::LAYOUT_COMPACT);
  auto input = FromWire(item);
  ASSERT_TRUE(input.ok()) << input.status().message();
  EXPECT_EQ(input.value().morphology, Morphology::kHexapod);
  EXPECT_EQ(input.value().rules.layout, NeuronLayout::kCompact);
}

TEST(WireEvaluationItem, UnspecifiedMorphologyIsRefused) {
  wire::EvaluationItem item = QuadrupedItem(209);
  item.set_morphology(wire::MORPHOLOGY_UNSPECIFIED);
  auto input = FromWire(item);
  ASSERT_FALSE(input.ok());
  EXPECT_TRUE(Contains(input.status().message(), "morphology"));
}

TEST(WireEvaluationItem, InputRoundTrip) {
  EvaluationInput input;
  input.morphology = Morphology::kQuadruped;
  input.genome = RandomQuadruped(8, WideBiasRanges());
  input.target_distance = 1.23;
  input.steps = 4321;
  input.seed = 0xfedcba9876543210ull;
  input.rules.integrator = Integrator::kForwardEuler;
  input.rules.touch = TouchRule::kAnyObject;
  input.rules.ranges = WideBiasRanges();
  wire::EvaluationItem item;
  ToWire(input, 1234, 56, &item);
  EXPECT_EQ(item.evaluation_id(), 1234u);
  EXPECT_EQ(item.run_id(), 56u);
  auto back = FromWire(item);
  ASSERT_TRUE(back.ok()) << back.status().message();
  const EvaluationInput& b = back.value();
  EXPECT_EQ(b.morphology, input.morphology);
  EXPECT_TRUE(SameGenome(b.genome, input.genome));
  EXPECT_EQ(b.target_distance, input.target_distance);
  EXPECT_EQ(b.steps, input.steps);
  EXPECT_EQ(b.seed, input.seed);
  EXPECT_EQ(b.rules.layout, input.rules.layout);
  EXPECT_EQ(b.rules.integrator, input.rules.integrator);
  EXPECT_EQ(b.rules.touch, input.rules.touch);
  EXPECT_EQ(b.rules.ranges.bias.lo, -4.0);
  EXPECT_EQ(b.rules.ranges.bias.hi, 4.0);

  input.rules = EvaluationRules{};
  input.genome = RandomQuadruped(9);
  ToWire(input, 1, 2, &item);
  auto paper = FromWire(item);
  ASSERT_TRUE(paper.ok());
  EXPECT_EQ(paper.value().rules.ranges.bias.hi, 1.0);
  EXPECT_EQ(paper.value().rules.integrator, Integrator::kRungeKutta4);
  EXPECT_EQ(paper.value().rules.touch, TouchRule::kTargetOnly);
}

// The campaign's bias range reaches the worker as it is (it once travelled as a wide/narrow flag).
TEST(WireEvaluationItem, BiasRangeOfTheCampaignSurvivesTheWire) {
  for (double bias_range : {0.5, 2.0, 8.0}) {
    SCOPED_TRACE(bias_range);
    GeneRanges ranges = PaperRanges();
    ranges.bias = {-bias_range, bias_range};
    EvaluationInput input;
    input.genome = RandomQuadruped(10, ranges);
    input.rules.ranges = ranges;
    wire::EvaluationItem item;
    ToWire(input, 1, 0, &item);
    auto back = FromWire(item);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back.value().rules.ranges.bias.lo, -bias_range);
    EXPECT_EQ(back.value().rules.ranges.bias.hi, bias_range);
    EXPECT_TRUE(ValidateGenome(back.value().genome, QuadrupedShape(), back.value().rules.ranges).ok());
  }
}

TEST(WireEvaluationResult, RoundTrip) {
  EvaluationResult r;
  r.fitness = 1.2345678901234567;
  r.success = true;
  r.first_success_step = 321;
  r.steps_simulated = 4000;
  r.early_stopped = true;
  r.exploded = true;
  r.explosion = "body 3 flung past the bound";
  r.displacement = -0.75;
  r.cpu_seconds = 0.0625;
  wire::EvaluationResult message;
  ToWire(r, 77, &message);
  EXPECT_EQ(message.evaluation_id(), 77u);
  EXPECT_TRUE(message.error().empty());
  wire::EvaluationResult parsed;
  ASSERT_TRUE(parsed.ParseFromString(message.SerializeAsString()));
  const EvaluationResult b = FromWire(parsed);
  EXPECT_EQ(b.fitness, r.fitness);
  EXPECT_EQ(b.success, r.success);
  EXPECT_EQ(b.first_success_step, r.first_success_step);
  EXPECT_EQ(b.steps_simulated, r.steps_simulated);
  EXPECT_EQ(b.early_stopped, r.early_stopped);
  EXPECT_EQ(b.exploded, r.exploded);
  EXPECT_EQ(b.explosion, r.explosion);
  EXPECT_EQ(b.displacement, r.displacement);
  EXPECT_EQ(b.cpu_seconds, r.cpu_seconds);

  const EvaluationResult defaults = FromWire(wire::EvaluationResult{});
  EXPECT_FALSE(defaults.success);
  EXPECT_EQ(defaults.first_success_step, 0);  // proto3 default, not the -1 of "no success"
}

}  // namespace
}  // namespace chainlab
