#include "dashboard/admitted_stream.h"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace chainlab {
namespace {

constexpr std::chrono::milliseconds kStopLook{100};  // how often a wait looks at stopping()

}  // namespace

AdmittedStream::AdmittedStream(AdmittedConnection& connection, std::chrono::milliseconds wait,
                               Clock::time_point deadline, const std::function<bool()>& stopping)
    : connection_(connection), wait_(wait), deadline_(deadline), stopping_(stopping) {}

bool AdmittedStream::WaitFor(short events) const {
  const Clock::time_point until = std::min(deadline_, Clock::now() + wait_);
  for (;;) {
    const Clock::time_point now = Clock::now();
    if (now >= until || stopping_()) return false;
    const auto slice = std::chrono::ceil<std::chrono::milliseconds>(std::min<Clock::duration>(until - now, kStopLook));
    pollfd p{connection_.socket.get(), events, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(slice.count()));
    if (ready < 0 && errno != EINTR) return false;
    if (ready > 0) return (p.revents & (POLLERR | POLLNVAL)) == 0 || (p.revents & events) != 0;
  }
}

bool AdmittedStream::is_readable() const { return consumed_ < connection_.received.size() || WaitFor(POLLIN); }

bool AdmittedStream::is_writable() const { return WaitFor(POLLOUT); }

ssize_t AdmittedStream::read(char* ptr, size_t size) {
  const std::string& received = connection_.received;
  if (consumed_ < received.size()) {
    const std::size_t n = std::min(size, received.size() - consumed_);
    std::memcpy(ptr, received.data() + consumed_, n);
    consumed_ += n;
    return static_cast<ssize_t>(n);
  }
  for (;;) {
    if (!WaitFor(POLLIN)) return -1;
    const ssize_t n = ::recv(connection_.socket.get(), ptr, size, 0);
    if (n >= 0) return n;
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
  }
}

ssize_t AdmittedStream::write(const char* ptr, size_t size) {
  for (;;) {
    if (!WaitFor(POLLOUT)) return -1;
    const ssize_t n = ::send(connection_.socket.get(), ptr, size, MSG_NOSIGNAL);
    if (n >= 0) return n;
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
  }
}

void AdmittedStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  ip = connection_.peer.address;
  port = connection_.peer.port;
}

void AdmittedStream::get_local_ip_and_port(std::string& ip, int& port) const {
  const SocketAddress local = LocalOf(connection_.socket.get());
  ip = local.address;
  port = local.port;
}

socket_t AdmittedStream::socket() const { return connection_.socket.get(); }

}  // namespace chainlab
