// A connection the door let in (dashboard/door.h) as cpp-httplib's Stream, so that the dashboard's
// httplib::Server parses and answers its request (dashboard/http.h HttpServer::ServeOne): the bytes
// the door already read come first, then the socket. Every wait for the socket is bounded three
// ways: `wait` for each read or write, the connection's `deadline` for all of them, and stopping()
// (looked at every 100 ms). The remote address is the one the door saw when it accepted.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <string>

#include "dashboard/door.h"
#include "dashboard/http.h"

namespace chainlab {

class AdmittedStream final : public httplib::Stream {
 public:
  using Clock = std::chrono::steady_clock;

  // REQUIRES: `connection` and `stopping` outlive the stream.
  AdmittedStream(AdmittedConnection& connection, std::chrono::milliseconds wait, Clock::time_point deadline,
                 const std::function<bool()>& stopping);

  // True if a read would return bytes without waiting longer than the bounds above.
  bool is_readable() const override;
  // True if the socket takes bytes now, or does so within the bounds above.
  bool is_writable() const override;
  // Up to `size` bytes: first those the door read, then from the socket. 0 when the client closed
  // the connection; -1 on an error or when a bound above ran out.
  ssize_t read(char* ptr, size_t size) override;
  // Writes some of `ptr` (at most `size` bytes, at least 1 when size > 0), without SIGPIPE; -1 on an
  // error or when a bound ran out.
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override;

 private:
  // Waits until the socket is ready for `events` (POLLIN or POLLOUT); false when a bound ran out or
  // the socket failed.
  bool WaitFor(short events) const;

  AdmittedConnection& connection_;
  const std::chrono::milliseconds wait_;
  const Clock::time_point deadline_;
  const std::function<bool()>& stopping_;
  std::size_t consumed_ = 0;  // bytes of connection_.received already read
};

}  // namespace chainlab
