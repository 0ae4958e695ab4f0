// Framing of the wire protocol: one serialized Envelope per ZeroMQ message, checked for size,
// well-formedness and protocol version before anything reads it. The protocol version is in
// common/version.h.in, once (a campaign records it too); docs/protocol.md says when to change it.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "chainlab.pb.h"
#include "common/status.h"
#include "common/version.h"

namespace chainlab {

// The largest message either side accepts (a batch of evaluations is a few hundred kB at most).
inline constexpr std::size_t kMaxMessageBytes = 16u << 20;

// The most evaluations a worker may announce it runs at once (Hello.capacity): a Hello outside 1 to
// this is refused (REJECT_BAD_HELLO); `chainlab worker --null-capacity` stays within it.
inline constexpr std::uint32_t kMaxHelloCapacity = 4096;

// Serializes `envelope` after setting its protocol version: this chainlab's, or `version` (a Reject
// answering a peer of another version in its own, so that it can read why it is refused).
std::string EncodeEnvelope(wire::Envelope& envelope, std::uint32_t version = kProtocolVersion);

// The oldest protocol whose Reject (a code, a reason, fatal) reads as ours does: a peer of this
// version or newer is refused in its own version.
inline constexpr std::uint32_t kOldestReadableReject = 2;

// Why a message could not be decoded.
enum class DecodeError {
  kOversized,        // larger than kMaxMessageBytes
  kMalformed,        // not a valid Envelope
  kEmpty,            // no protocol version and no body
  kProtocolVersion,  // another protocol version
  kNoBody,           // this version, but no body
};

// The outcome of DecodeEnvelope: an Envelope, or the typed reason it was refused.
class DecodedEnvelope {
 public:
  explicit DecodedEnvelope(wire::Envelope envelope) : envelope_(std::move(envelope)) {}
  DecodedEnvelope(DecodeError error, std::string message, std::uint32_t peer_version = 0)
      : error_(error), message_(std::move(message)), peer_version_(peer_version) {}

  bool ok() const { return envelope_.has_value(); }
  // REQUIRES: ok().
  const wire::Envelope& value() const { return *envelope_; }
  wire::Envelope& value() { return *envelope_; }
  // REQUIRES: !ok(). What was wrong, and a message that says it with the numbers.
  DecodeError error() const { return error_; }
  const std::string& message() const { return message_; }
  // How a receiver refuses such a message: the code, and fatal only for another protocol version
  // (the peer cannot fix the others by retrying, but they need not end its session either).
  wire::RejectCode reject_code() const;
  bool fatal() const { return !ok() && error_ == DecodeError::kProtocolVersion; }
  // With kProtocolVersion: the version the peer spoke.
  std::uint32_t peer_version() const { return peer_version_; }

 private:
  std::optional<wire::Envelope> envelope_;
  DecodeError error_ = DecodeError::kMalformed;
  std::string message_;
  std::uint32_t peer_version_ = 0;
};

// Parses a message: oversized, not a valid Envelope, empty, another protocol version (the message
// names both versions) or no body are refused with their DecodeError.
DecodedEnvelope DecodeEnvelope(const void* data, std::size_t size);

// A Reject envelope with its code, reason and fatality.
wire::Envelope MakeReject(wire::RejectCode code, const std::string& reason, bool fatal);

// The name of an envelope's body, for logs ("hello", "results", ...).
std::string BodyName(const wire::Envelope& envelope);

}  // namespace chainlab
