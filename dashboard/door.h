// The dashboard's door: the one thread that accepts connections on the public port and lets a
// connection in only once it has sent its whole request head, so that slow or greedy clients cannot
// hold the request threads (docs/dashboard.md, "The door: slow and greedy clients").
//
// One poll loop: accept -> refuse beyond the caps -> read heads -> hand on complete ones -> drop
// those past their deadline -> answer a head too long (414 or 431) and drain it before closing. A connection that has not sent its complete head (the request line and
// every header up to the empty line: the token too, where the dashboard has one) within
// kRequestHeadDeadline of being accepted is closed. One client address holds at most
// kConnectionsPerAddress connections at once, all together at most kMaxOpenConnections (counted
// until the connection is closed, wherever it is): beyond that a new connection is closed at once.
// Nothing here knows HTTP beyond where a head ends; the request is parsed and answered by whoever
// takes the connection (dashboard/admitted_stream.h, dashboard/server.cc).
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "common/status.h"
#include "dashboard/access.h"
#include "dashboard/connection_limit.h"
#include "dashboard/socket.h"

namespace chainlab {

// A browser or curl sends its head in one packet, within milliseconds of connecting; 2.5 s leaves
// room for a slow link and still frees a slow client's descriptor soon.
inline constexpr std::chrono::milliseconds kRequestHeadDeadline{2500};
// A browser opens at most 6 connections to one host. Behind one ssh tunnel or proxy, every user
// shares its address, and so these 8.
inline constexpr int kConnectionsPerAddress = 8;
// All addresses together: file descriptors (the usual soft limit is 1024 per process).
inline constexpr int kMaxOpenConnections = 512;
// A head longer than this is refused: 414 if its request line has not ended by then, else 431. The
// door answers, shuts its sending side and drains what the client still sends (at most
// kRefusalDrainBytes, for at most kRefusalDrainTime) before it closes, so that the client reads the
// answer instead of a reset (a close with unread bytes makes the kernel reset the connection).
// cpp-httplib itself refuses a request line over 8192 bytes (414) and a header line over 8192 (400):
// this is only a bound on what the door buffers.
inline constexpr std::size_t kMaxRequestHeadBytes = 64 * 1024;
inline constexpr std::size_t kRefusalDrainBytes = 4 * 1024 * 1024;
inline constexpr std::chrono::milliseconds kRefusalDrainTime{2000};

// The door's answer to a head over kMaxRequestHeadBytes, given what it received: 414 (URI Too Long)
// if the request line has no end in it, else 431 (Request Header Fields Too Large); a complete HTTP
// response with a JSON body and "Connection: close".
std::string TooLongAnswer(const std::string& received);

// A connection the door let in: its socket (non-blocking), the address the door saw, and every byte
// read from it so far (the complete head, perhaps followed by the start of a body). It keeps its
// place under the caps (its lease) until it is destroyed: destroy it when the connection is done.
struct AdmittedConnection {
  UniqueFd socket;
  SocketAddress peer;
  std::string received;
  ConnectionLimit::Lease lease;
};

// Where the head ends: the offset just past the empty line ("\r\n\r\n") that closes it, or
// std::string::npos if `received` holds no complete head yet.
std::size_t RequestHeadEnd(const std::string& received);

class Door {
 public:
  // Listens on `bind` (dashboard/socket.h ListenTcp: an error there, e.g. a port in use, is returned
  // here, before anything is served).
  static Result<std::unique_ptr<Door>> Listen(const BindAddress& bind);
  Door(const Door&) = delete;
  Door& operator=(const Door&) = delete;

  // The port listened on (the one chosen when the bind asked for port 0).
  int port() const { return port_; }

  // Runs the loop in the calling thread until stopping() is true (looked at least every 100 ms),
  // calling hand_on(connection) for each connection that sent its complete head in time. hand_on
  // is called from this thread and must not wait (queue the connection for another thread).
  // Connections not yet handed on are closed when Serve returns. Error if the listening socket
  // fails (accept fails for another reason than a lack of descriptors or memory, or poll fails).
  // REQUIRES: this Door outlives every AdmittedConnection it handed on (their leases).
  Status Serve(const std::function<bool()>& stopping, const std::function<void(AdmittedConnection)>& hand_on);

 private:
  Door(UniqueFd listener, int port);

  UniqueFd listener_;
  int port_;
  ConnectionLimit limit_{kConnectionsPerAddress, kMaxOpenConnections};
};

}  // namespace chainlab
