// Tests of proto/wire.h: envelope framing, version checks and their typed errors.
#include "proto/wire.h"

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

DecodedEnvelope Decode(const std::string& bytes) { return DecodeEnvelope(bytes.data(), bytes.size()); }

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
  ASSERT_TRUE(decoded.ok()) << decoded.message();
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
  ASSERT_TRUE(decoded.ok()) << decoded.message();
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
  for (const std::string& garbage : {std::string("\x0f\x01\x02\x03", 4), std::string(32, '\xff'),
                                     std::string("\x0a\x7f"
                                                 "abc",
                                                 5)}) {
    auto decoded = Decode(garbage);
    ASSERT_FALSE(decoded.ok());
    EXPECT_TRUE(Contains(decoded.message(), "malformed"));
    EXPECT_EQ(decoded.error(), DecodeError::kMalformed);
    EXPECT_EQ(decoded.reject_code(), wire::REJECT_MALFORMED);
    EXPECT_FALSE(decoded.fatal());
  }
}

TEST(WireEnvelope, AnotherProtocolVersionIsNamed) {
  wire::Envelope envelope;
  envelope.mutable_heartbeat();
  envelope.set_protocol_version(99);
  auto decoded = Decode(envelope.SerializeAsString());
  ASSERT_FALSE(decoded.ok());
  EXPECT_TRUE(Contains(decoded.message(), "99"));
  std::string ours = "(";  // (not "(" + ...: GCC 12 warns falsely on it, -Wrestrict)
  ours += std::to_string(kProtocolVersion) + ")";
  EXPECT_TRUE(Contains(decoded.message(), ours));
  EXPECT_EQ(decoded.error(), DecodeError::kProtocolVersion);
  EXPECT_EQ(decoded.reject_code(), wire::REJECT_PROTOCOL_VERSION);
  EXPECT_TRUE(decoded.fatal()) << "another version cannot be fixed by retrying";
}

TEST(WireEnvelope, MissingVersionIsAnotherVersion) {
  wire::Envelope envelope;
  envelope.mutable_heartbeat();
  auto decoded = Decode(envelope.SerializeAsString());  // version 0: not set
  ASSERT_FALSE(decoded.ok());
  EXPECT_TRUE(Contains(decoded.message(), "protocol version 0"));
  EXPECT_EQ(decoded.error(), DecodeError::kProtocolVersion);
}

TEST(WireEnvelope, EnvelopeWithoutBodyIsRefused) {
  wire::Envelope envelope;
  envelope.set_protocol_version(kProtocolVersion);
  auto decoded = Decode(envelope.SerializeAsString());
  ASSERT_FALSE(decoded.ok());
  EXPECT_TRUE(Contains(decoded.message(), "no body"));
  EXPECT_EQ(decoded.error(), DecodeError::kNoBody);
  EXPECT_EQ(decoded.reject_code(), wire::REJECT_MALFORMED);
  EXPECT_EQ(BodyName(envelope), "empty");
}

TEST(WireEnvelope, OversizedMessageNamesTheLimit) {
  const std::vector<char> bytes(kMaxMessageBytes + 1, 0);
  auto decoded = DecodeEnvelope(bytes.data(), bytes.size());
  ASSERT_FALSE(decoded.ok());
  EXPECT_TRUE(Contains(decoded.message(), std::to_string(kMaxMessageBytes)));
  EXPECT_TRUE(Contains(decoded.message(), std::to_string(kMaxMessageBytes + 1)));
  EXPECT_EQ(decoded.error(), DecodeError::kOversized);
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
  ASSERT_TRUE(decoded.ok()) << decoded.message();
  EXPECT_EQ(BodyName(decoded.value()), "drain");
}

TEST(WireEnvelope, AnEmptyMessageIsMalformed) {
  auto decoded = Decode("");
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.error(), DecodeError::kEmpty);
  EXPECT_EQ(decoded.reject_code(), wire::REJECT_MALFORMED);
}

TEST(WireReject, CarriesItsCodeReasonAndFatality) {
  wire::Envelope reject = MakeReject(wire::REJECT_UNKNOWN_WORKER, "unknown worker: send hello first", false);
  auto decoded = Decode(EncodeEnvelope(reject));
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(decoded.value().reject().code(), wire::REJECT_UNKNOWN_WORKER);
  EXPECT_EQ(decoded.value().reject().reason(), "unknown worker: send hello first");
  EXPECT_FALSE(decoded.value().reject().fatal());
}

}  // namespace
}  // namespace chainlab
