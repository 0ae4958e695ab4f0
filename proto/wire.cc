#include "proto/wire.h"

namespace chainlab {

std::string EncodeEnvelope(wire::Envelope& envelope, std::uint32_t version) {
  envelope.set_protocol_version(version);
  return envelope.SerializeAsString();
}

wire::RejectCode DecodedEnvelope::reject_code() const {
  if (ok()) return wire::REJECT_UNSPECIFIED;
  return error_ == DecodeError::kProtocolVersion ? wire::REJECT_PROTOCOL_VERSION : wire::REJECT_MALFORMED;
}

DecodedEnvelope DecodeEnvelope(const void* data, std::size_t size) {
  if (size > kMaxMessageBytes) {
    return {DecodeError::kOversized,
            "message of " + std::to_string(size) + " bytes exceeds the limit of " + std::to_string(kMaxMessageBytes)};
  }
  wire::Envelope envelope;
  if (!envelope.ParseFromArray(data, static_cast<int>(size))) {
    return {DecodeError::kMalformed,
            "malformed message (" + std::to_string(size) + " bytes are not a chainlab Envelope)"};
  }
  if (envelope.protocol_version() == 0 && envelope.body_case() == wire::Envelope::BODY_NOT_SET) {
    return {DecodeError::kEmpty, "malformed message (empty: no protocol version, no body)"};
  }
  if (envelope.protocol_version() != kProtocolVersion) {
    return {DecodeError::kProtocolVersion,
            "protocol version " + std::to_string(envelope.protocol_version()) + " is not this chainlab's (" +
                std::to_string(kProtocolVersion) + ")",
            envelope.protocol_version()};
  }
  if (envelope.body_case() == wire::Envelope::BODY_NOT_SET) return {DecodeError::kNoBody, "message has no body"};
  return DecodedEnvelope(std::move(envelope));
}

wire::Envelope MakeReject(wire::RejectCode code, const std::string& reason, bool fatal) {
  wire::Envelope envelope;
  wire::Reject* reject = envelope.mutable_reject();
  reject->set_code(code);
  reject->set_reason(reason);
  reject->set_fatal(fatal);
  return envelope;
}

std::string BodyName(const wire::Envelope& envelope) {
  switch (envelope.body_case()) {
    case wire::Envelope::kHello: return "hello";
    case wire::Envelope::kWelcome: return "welcome";
    case wire::Envelope::kRequest: return "request";
    case wire::Envelope::kResults: return "results";
    case wire::Envelope::kHeartbeat: return "heartbeat";
    case wire::Envelope::kDrain: return "drain";
    case wire::Envelope::kShutdown: return "shutdown";
    case wire::Envelope::kReject: return "reject";
    case wire::Envelope::kCancel: return "cancel";
    case wire::Envelope::BODY_NOT_SET: break;
  }
  return "empty";
}

}  // namespace chainlab
