// Framing of the wire protocol: one serialized Envelope per ZeroMQ message, checked for size,
// well-formedness and protocol version before anything reads it. The protocol version is here,
// once; docs/protocol.md says when to change it.
#pragma once

#include <cstddef>
#include <string>

#include "chainlab.pb.h"
#include "common/status.h"

namespace chainlab {

// Incremented whenever a change to proto/chainlab.proto would be misread by an older peer.
inline constexpr std::uint32_t kProtocolVersion = 1;

// The largest message either side accepts (a batch of evaluations is a few hundred kB at most).
inline constexpr std::size_t kMaxMessageBytes = 16u << 20;

// Serializes `envelope` after setting its protocol version.
std::string EncodeEnvelope(wire::Envelope& envelope);

// Parses a message. Errors: oversized, not a valid Envelope, no body, or another protocol version
// (the message names both versions).
Result<wire::Envelope> DecodeEnvelope(const void* data, std::size_t size);

// The name of an envelope's body, for logs ("hello", "results", ...).
std::string BodyName(const wire::Envelope& envelope);

}  // namespace chainlab
