#include "dashboard/socket.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "common/net_address.h"

namespace chainlab {
namespace {

// Text and port of a socket address (IPv4 or IPv6); empty text for another family.
SocketAddress AddressText(const sockaddr_storage& address) {
  SocketAddress result;
  char text[INET6_ADDRSTRLEN] = {};
  if (address.ss_family == AF_INET) {
    const auto& v4 = reinterpret_cast<const sockaddr_in&>(address);
    if (inet_ntop(AF_INET, &v4.sin_addr, text, sizeof text) != nullptr) result.address = text;
    result.port = ntohs(v4.sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto& v6 = reinterpret_cast<const sockaddr_in6&>(address);
    if (inet_ntop(AF_INET6, &v6.sin6_addr, text, sizeof text) != nullptr) result.address = text;
    result.port = ntohs(v6.sin6_port);
  }
  return result;
}

}  // namespace

UniqueFd::UniqueFd(UniqueFd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

UniqueFd& UniqueFd::operator=(UniqueFd&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

UniqueFd::~UniqueFd() {
  if (fd_ >= 0) ::close(fd_);
}

Result<UniqueFd> ListenTcp(const BindAddress& bind) {
  const std::string where = BracketedHost(bind.host) + ":" + std::to_string(bind.port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(bind.port);
  if (int error = getaddrinfo(bind.host.c_str(), port.c_str(), &hints, &found); error != 0) {
    return Status::IoError("cannot listen on " + where + ": " + gai_strerror(error));
  }
  std::string problem = "no address";
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
    UniqueFd socket(::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol));
    if (!socket.valid()) {
      problem = std::strerror(errno);
      continue;
    }
    const int yes = 1, no = 0;
    setsockopt(socket.get(), SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (a->ai_family == AF_INET6) setsockopt(socket.get(), IPPROTO_IPV6, IPV6_V6ONLY, &no, sizeof no);
    if (::bind(socket.get(), a->ai_addr, a->ai_addrlen) != 0 || ::listen(socket.get(), SOMAXCONN) != 0) {
      problem = std::strerror(errno);
      continue;
    }
    freeaddrinfo(found);
    return socket;
  }
  freeaddrinfo(found);
  return Status::IoError("cannot listen on " + where + ": " + problem);
}

int LocalPort(int fd) { return LocalOf(fd).port; }

Result<std::optional<Accepted>> AcceptOne(int listener) {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  UniqueFd socket(accept4(listener, reinterpret_cast<sockaddr*>(&address), &length, SOCK_NONBLOCK | SOCK_CLOEXEC));
  if (socket.valid()) return std::optional<Accepted>(Accepted{std::move(socket), AddressText(address)});
  const int error = errno;
  switch (error) {
    case EAGAIN:
#if EWOULDBLOCK != EAGAIN
    case EWOULDBLOCK:
#endif
    case ECONNABORTED:
    case EPROTO:
    case EINTR: return std::optional<Accepted>();
    case EMFILE:
    case ENFILE:
    case ENOBUFS:
    case ENOMEM: return Status::FailedPrecondition(std::string("accept: ") + std::strerror(error));
    default: return Status::IoError(std::string("accept: ") + std::strerror(error));
  }
}

SocketAddress LocalOf(int fd) {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) return {};
  return AddressText(address);
}

void SendWithoutWaiting(int fd, const std::string& bytes) {
  [[maybe_unused]] const ssize_t sent = ::send(fd, bytes.data(), bytes.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
}

}  // namespace chainlab
