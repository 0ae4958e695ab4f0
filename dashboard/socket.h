// The few POSIX socket calls of the dashboard's door (dashboard/door.h), with errors as values: a
// file descriptor that closes itself, the listening socket, and a connection's peer address as text.
#pragma once

#include <optional>
#include <string>

#include "common/status.h"
#include "dashboard/access.h"

namespace chainlab {

// Owns one file descriptor (or none: -1) and closes it when destroyed. Movable, not copyable.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& other) noexcept;
  UniqueFd& operator=(UniqueFd&& other) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd();

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

// A TCP socket listening on `bind` (an IPv4 or IPv6 address, or a name getaddrinfo resolves, e.g.
// "localhost"; port 0: any free port), non-blocking and close-on-exec, SO_REUSEADDR, an IPv6
// socket also taking IPv4 (as cpp-httplib's own listening socket did). Error (IoError naming the
// address) if no address of `bind` can be bound, e.g. a port in use.
Result<UniqueFd> ListenTcp(const BindAddress& bind);

// The port a bound socket listens on; 0 if getsockname fails.
int LocalPort(int fd);

// One end of a connection: its address as text ("127.0.0.1", "::1", "::ffff:10.0.0.5") and port.
struct SocketAddress {
  std::string address;
  int port = 0;
};

// A connection accepted from listening socket `listener`, non-blocking and close-on-exec, with the
// address of its peer as the kernel saw it.
struct Accepted {
  UniqueFd socket;
  SocketAddress peer;
};

// The next connection waiting on `listener`. nullopt when none is waiting, or when the one waiting
// went away before it was taken (ECONNABORTED, EPROTO, EINTR): call again later. FailedPrecondition
// when the process or the system is out of descriptors or memory (EMFILE, ENFILE, ENOBUFS, ENOMEM):
// the connection stays queued, try again after a pause. IoError for anything else (the listening
// socket is unusable). Each error names errno's text.
Result<std::optional<Accepted>> AcceptOne(int listener);

// The local address and port of socket `fd`; empty and 0 if getsockname fails.
SocketAddress LocalOf(int fd);

// Sends what of `bytes` the socket takes now, without waiting and without SIGPIPE; best effort
// (for the door's last words before it closes a connection).
void SendWithoutWaiting(int fd, const std::string& bytes);

}  // namespace chainlab
