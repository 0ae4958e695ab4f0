// The master's ZAP handler (ZeroMQ RFC 27): the gate every CURVE client passes before a single
// message of it reaches the scheduler. libzmq hands each CURVE handshake to the REP socket bound
// at inproc://zeromq.zap.01 in the socket's context; this handler answers 200 for a client whose
// public key is on the allow-list and 400 for any other key or mechanism, and logs each refusal
// (at warn: peer address and Z85 key) and the first acceptance of each key (at info).
//
// It is served from the scheduler's poll loop (master/scheduler.cc), not from a thread of its own:
// the loop already wakes on every socket it polls, a handshake waits at most one loop turn (the
// loop never blocks longer than one SQLite commit), and one thread keeps the allow-list and the
// log free of locks.
//
// REQUIRES, for the gate to hold: Bind() succeeded before the CURVE server socket binds. libzmq
// 4.3 lets every CURVE client in when no handler is bound (ZMQ_ZAP_ENFORCE_DOMAIN is a draft API).
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "common/status.h"
#include "master/identities.h"
#include "proto/repeat_limiter.h"

namespace chainlab {

inline constexpr const char* kZapEndpoint = "inproc://zeromq.zap.01";
inline constexpr const char* kZapDomain = "chainlab";  // set as ZMQ_ZAP_DOMAIN on the master's ROUTER

// At most this many requests are answered per ServeWaiting() (one poll-loop turn). One answer costs
// microseconds; a handshake flood (hundreds of clients connecting at once, or reconnecting every
// 100 ms) then adds well under a millisecond to a turn, so heartbeats, leases and commits are never
// starved. The rest wait in the socket, which stays readable, for the next turns.
inline constexpr int kMaxZapRequestsPerTurn = 64;

class ZapHandler {
 public:
  // `allowed`: the Z85 public keys let in; `own_addresses`: the master's own interfaces' addresses
  // (OwnAddresses, common/host.h), of the machine "local" as loopback is. `context` must outlive
  // this object.
  ZapHandler(zmq::context_t& context, const std::vector<std::string>& allowed, std::set<std::string> own_addresses);
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

  // Binds the handler's socket. Fails if the endpoint is taken (another handler in this context).
  Status Bind();

  // For the poll loop: the socket to wait on for requests.
  zmq::socket_t& socket() { return socket_; }

  // Answers the requests waiting, oldest first, at most kMaxZapRequestsPerTurn of them; never
  // blocks. Returns how many it answered (0: none was waiting, or the socket failed: logged).
  int ServeWaiting();

  // Replaces the allow-list (a re-read of --allow): later handshakes are decided against it.
  void SetAllowed(const std::vector<std::string>& allowed);
  // Refuses `key` from `machine` (MachineOfAddress of the connection's address) from now on,
  // whatever the allow-list says: a worker the master cut off. The same key from other machines (a
  // key shared by a cluster) is still let in.
  void Deny(const PublicKey& key, const Machine& machine) { denied_.insert({key, machine}); }
  // Undoes Deny (an operator lifted the cut-off): `key` from `machine` is decided by the allow-list
  // again. No effect if it was not denied.
  void Undeny(const PublicKey& key, const Machine& machine) { denied_.erase({key, machine}); }
  bool Denied(const PublicKey& key, const Machine& machine) const { return denied_.count({key, machine}) > 0; }
  bool Allowed(const PublicKey& key, const Machine& machine) const {
    return allowed_.count(key) > 0 && !Denied(key, machine);
  }

  // How many requests were answered 200 (accepted) and otherwise (refused) so far.
  std::int64_t accepted() const { return accepted_; }
  std::int64_t refused() const { return refused_; }

 private:
  // The reply to one request (frames as received); logs the decision.
  std::vector<std::string> Decide(const std::vector<std::string>& request);

  zmq::socket_t socket_;
  std::set<PublicKey> allowed_;
  std::set<std::pair<PublicKey, Machine>> denied_;  // cut off by the master
  std::set<std::string> own_addresses_;

  std::set<PublicKey> announced_;  // keys whose acceptance was logged
  RepeatLimiter refusal_log_;
  std::int64_t accepted_ = 0, refused_ = 0;
};

}  // namespace chainlab
