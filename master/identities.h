// The identities the master tells apart, each its own type over the string it is on the wire and in
// the store, so that a map keyed by one cannot be looked up by another and a parameter cannot be
// given the wrong one:
//   RoutingId  a connection: the ZeroMQ routing id the ROUTER gives it (the identity frame), new at
//              every reconnect; bytes, not text (logged with Hex).
//   WorkerId   the id a worker declares in its Hello (e.g. "host:pid/index"): its word, for records
//              and logs; a worker that reconnects keeps it.
//   Machine    what a connection's peer address is of: MachineOfAddress (common/net_address.h),
//              kOwnMachine for the master's own addresses, else the address; what verification counts as
//              a machine (master/verification.h).
//   PublicKey  the Z85 CURVE public key the ZAP handler let a connection in with; empty in plaintext.
//   Culprit    who is cut off for an answer (Answer::Culprit): with a key, that key from that
//              machine; without one, the worker.
//
// Conversions happen at the edges only (socket frames, protobuf fields, store rows, allow-list
// files, log lines): a string becomes an identity explicitly, and `.str()` gives it back. The
// wire (proto/) and the store (store/) keep strings.
#pragma once

#include <cstddef>
#include <functional>
#include <ostream>
#include <string>
#include <utility>

namespace chainlab {

// A string that names one kind of identity (`Tag`); identities of two kinds never compare.
template <class Tag>
class Identity {
 public:
  Identity() = default;  // empty: "none" (a plaintext key, an unknown machine)
  explicit Identity(std::string value) : value_(std::move(value)) {}

  const std::string& str() const { return value_; }
  bool empty() const { return value_.empty(); }

  friend bool operator==(const Identity& a, const Identity& b) { return a.value_ == b.value_; }
  friend bool operator!=(const Identity& a, const Identity& b) { return a.value_ != b.value_; }
  friend bool operator<(const Identity& a, const Identity& b) { return a.value_ < b.value_; }
  // For test failure messages (logs use .str(): fmt does not read this).
  friend std::ostream& operator<<(std::ostream& out, const Identity& id) { return out << id.value_; }

 private:
  std::string value_;
};

using RoutingId = Identity<struct RoutingIdTag>;
using WorkerId = Identity<struct WorkerIdTag>;
using Machine = Identity<struct MachineTag>;
using PublicKey = Identity<struct PublicKeyTag>;
using Culprit = Identity<struct CulpritTag>;

}  // namespace chainlab

template <class Tag>
struct std::hash<chainlab::Identity<Tag>> {
  std::size_t operator()(const chainlab::Identity<Tag>& id) const noexcept {
    return std::hash<std::string>{}(id.str());
  }
};
