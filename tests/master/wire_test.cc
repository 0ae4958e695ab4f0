// Tests of proto/wire.h (envelope framing and version checks) and worker/wire_evaluation.h (the
// evaluation messages and the checks a worker applies to them), as the master relies on them.
#include "proto/wire.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/genome.h"
#include "common/rng.h"
#include "master_test_util.h"
#include "worker/wire_evaluation.h"

namespace chainlab {
namespace {

using testing::Contains;
using testing::SameGenome;

Result<wire::Envelope> Decode(const std::string& bytes) { return DecodeEnvelope(bytes.data(), bytes.size()); }

GenomeShape Quadruped() { return GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kStandard); }

Genome RandomQuadruped(std::uint64_t seed, const GeneRanges& ranges = PaperRanges()) {
  Rng rng(seed);
  return RandomGenome(Quadruped(), ranges, rng);
}

wire::EvaluationItem QuadrupedItem(std::size_t genes) {
  wire::EvaluationItem item;
  item.set_evaluation_id(17);
  item.set_run_id(3);
  item.set_morphology(wire::QUADRUPED);
  const Genome genome = RandomQuadruped(1);
  for (std::size_t i = 0; i < genes; ++i) item.add_genome(genome.genes()[i % genome.size()]);
  item.set_target_distance(0.5);
  item.set_steps(100);
  item.set_seed(99);
  return item;
}

TEST(WireEnvelope, EncodeDecodeRoundTrip) {
  wire::Envelope envelope;
  wire::Hello* hello = envelope.mutable_hello();
  hello->set_worker_id("host:42");
  hello->set_host("host");
  hello->set_pid(42);
  hello->set_capacity(2);
  hello->set_model_fingerprint("abc");
  hello->set_null_evaluator(true);
  const std::string bytes = EncodeEnvelope(envelope);
  EXPECT_EQ(envelope.protocol_version(), kProtocolVersion);
  auto decoded = Decode(bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.status().message();
  EXPECT_EQ(decoded.value().protocol_version(), kProtocolVersion);
  ASSERT_EQ(decoded.value().body_case(), wire::Envelope::kHello);
  EXPECT_EQ(decoded.value().hello().worker_id(), "host:42");
  EXPECT_EQ(decoded.value().hello().pid(), 42u);
  EXPECT_EQ(decoded.value().hello().capacity(), 2u);
  EXPECT_EQ(decoded.value().hello().model_fingerprint(), "abc");
  EXPECT_TRUE(decoded.value().hello().null_evaluator());
  EXPECT_EQ(BodyName(decoded.value()), "hello");
}

TEST(WireEnvelope, EncodeOverwritesAWrongVersion) {
  wire::Envelope envelope;
  envelope.set_protocol_version(99);
  envelope.mutable_heartbeat();
  auto decoded = Decode(EncodeEnvelope(envelope));
  ASSERT_TRUE(decoded.ok()) << decoded.status().message();
  EXPECT_EQ(BodyName(decoded.value()), "heartbeat");
}

TEST(WireEnvelope, RequestWithGenomesRoundTripsBitForBit) {
  wire::Envelope envelope;
  wire::EvaluationItem* item = envelope.mutable_request()->add_items();
  *item = QuadrupedItem(209);
  item->set_genome(5, 0.1 + 0.2);
  auto decoded = Decode(EncodeEnvelope(envelope));
  ASSERT_TRUE(decoded.ok());
  ASSERT_EQ(decoded.value().request().items_size(), 1);
  const wire::EvaluationItem& back = decoded.value().request().items(0);
  ASSERT_EQ(back.genome_size(), 209);
  for (int i = 0; i < 209; ++i) EXPECT_EQ(back.genome(i), item->genome(i)) << i;
}

TEST(WireEnvelope, GarbageIsMalformed) {
  for (const std::string& garbage :
       {std::string("\x0f\x01\x02\x03", 4), std::string(32, '\xff'), std::string("\x0a\x7f" "abc", 5)}) {
    auto decoded = Decode(garbage);
    ASSERT_FALSE(decoded.ok());
    EXPECT_TRUE(Contains(decoded.status().message(), "malformed"));
  }
}

TEST(WireEnvelope, AnotherProtocolVersionIsNamed) {
  wire::Envelope envelope;
  envelope.mutable_heartbeat();
  envelope.set_protocol_version(99);
  auto decoded = Decode(envelope.SerializeAsString());
  ASSERT_FALSE(decoded.ok());
  EXPECT_TRUE(Contains(decoded.status().message(), "99"));
  EXPECT_TRUE(Contains(decoded.status().message(), "(" + std::to_string(kProtocolVersion) + ")"));
}

TEST(WireEnvelope, MissingVersionIsAnotherVersion) {
  wire::Envelope envelope;
  envelope.mutable_heartbeat();
  auto decoded = Decode(envelope.SerializeAsString());  // version 0: not set
  ASSERT_FALSE(decoded.ok());
  EXPECT_TRUE(Contains(decoded.status().message(), "protocol version 0"));
}

TEST(WireEnvelope, EnvelopeWithoutBodyIsRefused) {
  wire::Envelope envelope;
  envelope.set_protocol_version(kProtocolVersion);
  auto decoded = Decode(envelope.SerializeAsString());
  ASSERT_FALSE(decoded.ok());
  EXPECT_TRUE(Contains(decoded.status().message(), "no body"));
  EXPECT_EQ(BodyName(envelope), "empty");
}

TEST(WireEnvelope, OversizedMessageNamesTheLimit) {
  const std::vector<char> bytes(kMaxMessageBytes + 1, 0);
  auto decoded = DecodeEnvelope(bytes.data(), bytes.size());
  ASSERT_FALSE(decoded.ok());
  EXPECT_TRUE(Contains(decoded.status().message(), std::to_string(kMaxMessageBytes)));
  EXPECT_TRUE(Contains(decoded.status().message(), std::to_string(kMaxMessageBytes + 1)));
}

TEST(WireEnvelope, MessageAtTheLimitIsParsed) {
  // A Drain whose reason fills the message up to exactly kMaxMessageBytes.
  wire::Envelope envelope;
  envelope.set_protocol_version(kProtocolVersion);
  envelope.mutable_drain()->set_reason(std::string(kMaxMessageBytes - 16, 'x'));
  std::string bytes = envelope.SerializeAsString();
  ASSERT_LE(bytes.size(), kMaxMessageBytes);
  envelope.mutable_drain()->set_reason(std::string(kMaxMessageBytes - 16 + (kMaxMessageBytes - bytes.size()), 'x'));
  bytes = envelope.SerializeAsString();
  ASSERT_EQ(bytes.size(), kMaxMessageBytes);
  auto decoded = Decode(bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.status().message();
  EXPECT_EQ(BodyName(decoded.value()), "drain");
}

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
    EXPECT_TRUE(ValidateGenome(back.value().genome, Quadruped(), back.value().rules.ranges).ok());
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

TEST(WireNullEvaluation, DeterministicWithFitnessInRange) {
  int successes = 0;
  for (std::uint64_t seed = 0; seed < 3000; ++seed) {
    wire::EvaluationItem item = QuadrupedItem(0);
    const Genome genome = RandomQuadruped(seed);
    item.mutable_genome()->Assign(genome.genes().begin(), genome.genes().end());
    item.set_steps(150);
    const EvaluationResult a = NullEvaluation(item);
    const EvaluationResult b = NullEvaluation(item);
    ASSERT_EQ(a.fitness, b.fitness);
    ASSERT_EQ(a.success, b.success);
    ASSERT_GE(a.fitness, 0.0);
    ASSERT_LE(a.fitness, 2.0);
    ASSERT_EQ(a.success, a.fitness >= 1.0) << "eqn 3 scores in [1, 2] exactly when the tips touch";
    ASSERT_EQ(a.steps_simulated, 150);
    successes += a.success;
  }
  EXPECT_LT(successes, 30);  // about one in a thousand
  wire::EvaluationItem x = QuadrupedItem(209);
  wire::EvaluationItem y = x;
  y.set_genome(0, y.genome(0) + 1e-9);
  EXPECT_NE(NullEvaluation(x).fitness, NullEvaluation(y).fitness);
  wire::EvaluationItem z = x;
  z.set_target_distance(x.target_distance() + 0.01);
  EXPECT_NE(NullEvaluation(x).fitness, NullEvaluation(z).fitness);
}

}  // namespace
}  // namespace chainlab
