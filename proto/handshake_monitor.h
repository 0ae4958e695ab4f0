// Handshake failures of one ZeroMQ socket, read from libzmq's socket monitor (zmq_socket_monitor
// on an inproc PAIR socket). A failed handshake is otherwise invisible: no message arrives and the
// peer silently reconnects. The master logs them (a plaintext client, a client with the wrong
// server key); a worker learns from them that the master refused its key.
//
// libzmq 4.3's monitor events name the socket's own endpoint, not the peer's address: the peer's
// address is only known to the ZAP handler (master/zap_handler.h), which sees clients that get as
// far as presenting a CURVE key.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <zmq.hpp>

namespace chainlab {

struct HandshakeFailure {
  enum class Kind {
    kNoDetail,  // the connection ended during the handshake; `value` is an errno
    kProtocol,  // a ZMTP or mechanism error; `value` is a ZMQ_PROTOCOL_ERROR_* code
    kAuth,      // the server's ZAP handler refused; `value` is its status code (400)
  };
  Kind kind = Kind::kNoDetail;
  std::uint32_t value = 0;
  std::string endpoint;  // the monitored socket's endpoint the event concerns
};

// "cryptographic error (...)" etc.: what the failure means, without a hint about who is at fault.
std::string DescribeHandshakeFailure(const HandshakeFailure& failure);

// True for a security mechanism mismatch (ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH): one side
// uses CURVE and the other not (a plaintext client against a CURVE master, or the reverse).
bool IsMechanismMismatch(const HandshakeFailure& failure);
// True for a CURVE cryptographic error (ZMQ_PROTOCOL_ERROR_ZMTP_CRYPTOGRAPHIC): the handshake's
// boxes do not open, typically a client with the wrong server public key.
bool IsCryptographicError(const HandshakeFailure& failure);

// At most this many events are read per Drain(): a flood of failed handshakes (a misconfigured
// cluster reconnecting every 100 ms) then costs a poll-loop turn a bounded few microseconds, and
// heartbeats and commits are never starved; the rest stay queued for the next turns. 64 is
// above what a few hundred peers retrying every 100 ms produce in one ~10-250 ms turn.
inline constexpr std::size_t kMaxHandshakeEventsPerDrain = 64;

class HandshakeMonitor {
 public:
  // Starts monitoring `monitored` (REQUIRES: before it binds or connects, so that no event is
  // missed; `context` is its context; no other monitor on `monitored`, as libzmq keeps one per
  // socket). Both must outlive this object. If libzmq refuses, ok() is false and Drain() returns
  // nothing: the socket still works, only unmonitored.
  // The events travel over an inproc endpoint named after the monitored socket's address
  // ("inproc://chainlab.handshake-monitor.0x...-N"), unique among the context's live sockets
  // without any process-wide counter; N counts attempts, for an endpoint of a just-closed
  // socket at the same address that libzmq has not yet released.
  HandshakeMonitor(zmq::context_t& context, zmq::socket_t& monitored);
  ~HandshakeMonitor();
  HandshakeMonitor(const HandshakeMonitor&) = delete;
  HandshakeMonitor& operator=(const HandshakeMonitor&) = delete;

  bool ok() const { return started_; }
  // The handshake failures reported since the last call, oldest first, at most
  // kMaxHandshakeEventsPerDrain of them (the rest are returned by later calls); never blocks.
  std::vector<HandshakeFailure> Drain();

 private:
  zmq::socket_t& monitored_;
  zmq::socket_t events_;
  bool started_ = false;
};

}  // namespace chainlab
