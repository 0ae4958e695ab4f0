#include "proto/handshake_monitor.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace chainlab {
namespace {

constexpr int kEvents =
    ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_AUTH;

// Tries of MonitorEndpoint's names: a bind can only collide with the endpoint of a monitored socket
// at the same address that was just closed and is still being torn down by libzmq's reaper.
constexpr int kEndpointAttempts = 4;

// The inproc endpoint of `monitored`'s monitor, attempt `attempt` (inproc names are per context).
std::string MonitorEndpoint(const zmq::socket_t& monitored, int attempt) {
  char address[32];
  std::snprintf(address, sizeof address, "%p", static_cast<const void*>(monitored.handle()));
  return std::string("inproc://chainlab.handshake-monitor.") + address + "-" + std::to_string(attempt);
}

}  // namespace

std::string DescribeHandshakeFailure(const HandshakeFailure& failure) {
  switch (failure.kind) {
    case HandshakeFailure::Kind::kNoDetail:
      return std::string("connection closed during the handshake (") + std::strerror(static_cast<int>(failure.value)) +
             ")";
    case HandshakeFailure::Kind::kAuth:
      return "authentication refused (ZAP status " + std::to_string(failure.value) + ")";
    case HandshakeFailure::Kind::kProtocol:
      if (IsMechanismMismatch(failure)) return "security mechanism mismatch (one side uses CURVE, the other not)";
      if (IsCryptographicError(failure))
        return "cryptographic error (the client does not have the server's public key)";
      char code[32];
      std::snprintf(code, sizeof code, "%#x", failure.value);
      return std::string("protocol error ") + code;
  }
  return "handshake failed";
}

bool IsMechanismMismatch(const HandshakeFailure& failure) {
  return failure.kind == HandshakeFailure::Kind::kProtocol &&
         failure.value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH;
}

bool IsCryptographicError(const HandshakeFailure& failure) {
  return failure.kind == HandshakeFailure::Kind::kProtocol && failure.value == ZMQ_PROTOCOL_ERROR_ZMTP_CRYPTOGRAPHIC;
}

HandshakeMonitor::HandshakeMonitor(zmq::context_t& context, zmq::socket_t& monitored)
    : monitored_(monitored), events_(context, zmq::socket_type::pair) {
  std::string endpoint;
  for (int attempt = 0;; ++attempt) {
    if (attempt == kEndpointAttempts) return;
    endpoint = MonitorEndpoint(monitored_, attempt);
    if (zmq_socket_monitor(monitored_.handle(), endpoint.c_str(), kEvents) == 0) break;
    if (zmq_errno() != EADDRINUSE) return;
  }
  events_.set(zmq::sockopt::linger, 0);
  try {
    events_.connect(endpoint);
  } catch (const zmq::error_t&) {
    zmq_socket_monitor(monitored_.handle(), nullptr, 0);
    return;
  }
  started_ = true;
}

HandshakeMonitor::~HandshakeMonitor() {
  if (started_) zmq_socket_monitor(monitored_.handle(), nullptr, 0);
}

std::vector<HandshakeFailure> HandshakeMonitor::Drain() {
  std::vector<HandshakeFailure> failures;
  if (!started_) return failures;
  // Each turn reads one event (or a stray frame); bounded by the cap and by the reads themselves.
  for (std::size_t reads = 0; failures.size() < kMaxHandshakeEventsPerDrain && reads < 2 * kMaxHandshakeEventsPerDrain;
       ++reads) {
    // An event is two frames: 6 bytes (uint16 event, uint32 value, native order), the endpoint.
    zmq::message_t header, endpoint;
    zmq::recv_result_t got;
    try {
      got = events_.recv(header, zmq::recv_flags::dontwait);
      if (!got) return failures;
      if (!header.more() || !events_.recv(endpoint, zmq::recv_flags::dontwait)) continue;
    } catch (const zmq::error_t&) {  // EINTR: the rest is read next time
      return failures;
    }
    if (header.size() < 6) continue;
    std::uint16_t event = 0;
    std::uint32_t value = 0;
    std::memcpy(&event, header.data(), sizeof event);
    std::memcpy(&value, static_cast<const char*>(header.data()) + 2, sizeof value);
    HandshakeFailure failure;
    if (event == ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL) failure.kind = HandshakeFailure::Kind::kNoDetail;
    else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) failure.kind = HandshakeFailure::Kind::kProtocol;
    else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) failure.kind = HandshakeFailure::Kind::kAuth;
    else continue;
    failure.value = value;
    failure.endpoint = endpoint.to_string();
    failures.push_back(std::move(failure));
  }
  return failures;
}

}  // namespace chainlab
