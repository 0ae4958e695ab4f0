#include "dashboard/door.h"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

namespace chainlab {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::chrono::milliseconds kLongestWait{100};  // how often the loop looks at stopping()
constexpr std::chrono::milliseconds kAcceptPause{100};  // after accept ran out of descriptors or memory
constexpr int kAcceptsPerTurn = 64;  // so that a flood of connections does not starve the heads' reading
constexpr std::size_t kReadChunk = 4096;

// A connection accepted but not yet let in.
struct Waiting {
  AdmittedConnection connection;
  Clock::time_point deadline;  // for its complete head
};

enum class Head { kIncomplete, kComplete, kTooLong, kGone };

// Reads what the client has sent by now onto `received`, stopping at a complete head.
Head ReadHead(int fd, std::string& received) {
  char chunk[kReadChunk];
  for (;;) {
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
    if (n > 0) {
      received.append(chunk, static_cast<std::size_t>(n));
      const std::size_t end = RequestHeadEnd(received);
      if (end != std::string::npos && end <= kMaxRequestHeadBytes) return Head::kComplete;
      if (received.size() > kMaxRequestHeadBytes) return Head::kTooLong;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return Head::kIncomplete;
    return Head::kGone;  // closed by the client, or reset
  }
}

// A refused connection: answered and shut for sending, drained until the client closes, the drain's
// bytes or time run out (then closed; its lease is given back).
struct Draining {
  UniqueFd socket;
  ConnectionLimit::Lease lease;
  Clock::time_point deadline;
  std::size_t drained = 0;
};

// Reads and discards what the client sends; true while the drain should go on.
bool Drain(Draining& d) {
  char chunk[kReadChunk];
  for (;;) {
    const ssize_t n = ::recv(d.socket.get(), chunk, sizeof chunk, 0);
    if (n > 0) {
      d.drained += static_cast<std::size_t>(n);
      if (d.drained >= kRefusalDrainBytes) return false;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    return n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK);  // 0: the client closed; else an error
  }
}

}  // namespace

std::string TooLongAnswer(const std::string& received) {
  const bool line_ended = received.find("\r\n") != std::string::npos;
  const int status = line_ended ? 431 : 414;
  const std::string what = line_ended ? "the request head is longer than " : "the request line is longer than ";
  const std::string body =
      nlohmann::json{{"error", what + std::to_string(kMaxRequestHeadBytes) + " bytes"}, {"status", status}}.dump();
  return "HTTP/1.1 " + std::to_string(status) +
         (line_ended ? " Request Header Fields Too Large" : " URI Too Long") +
         "\r\nContent-Type: application/json\r\nCache-Control: no-store\r\nConnection: close\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\n\r\n" + body;
}

std::size_t RequestHeadEnd(const std::string& received) {
  const std::size_t blank = received.find("\r\n\r\n");
  return blank == std::string::npos ? std::string::npos : blank + 4;
}

Door::Door(UniqueFd listener, int port) : listener_(std::move(listener)), port_(port) {}

Result<std::unique_ptr<Door>> Door::Listen(const BindAddress& bind) {
  auto listener = ListenTcp(bind);
  if (!listener.ok()) return listener.status();
  const int port = LocalPort(listener.value().get());
  if (port <= 0) return Status::IoError("cannot tell which port " + bind.host + " listens on");
  return std::unique_ptr<Door>(new Door(std::move(listener).value(), port));
}

Status Door::Serve(const std::function<bool()>& stopping, const std::function<void(AdmittedConnection)>& hand_on) {
  std::vector<Waiting> waiting;
  std::vector<Draining> draining;
  std::vector<pollfd> polled;
  Clock::time_point accept_again = Clock::time_point::min();
  while (!stopping()) {
    // 1. Wait for a new connection (unless accepting is paused), bytes from a waiting client, or the
    //    nearest deadline; at most kLongestWait.
    const Clock::time_point now = Clock::now();
    Clock::time_point wake = now + kLongestWait;
    polled.assign(1, pollfd{now >= accept_again ? listener_.get() : -1, POLLIN, 0});
    for (const Waiting& w : waiting) {
      polled.push_back(pollfd{w.connection.socket.get(), POLLIN, 0});
      wake = std::min(wake, w.deadline);
    }
    for (const Draining& d : draining) {
      polled.push_back(pollfd{d.socket.get(), POLLIN, 0});
      wake = std::min(wake, d.deadline);
    }
    const auto wait = std::chrono::ceil<std::chrono::milliseconds>(wake - now).count();
    if (::poll(polled.data(), polled.size(), static_cast<int>(std::max<decltype(wait)>(0, wait))) < 0 &&
        errno != EINTR) {
      return Status::IoError(std::string("the dashboard's door: poll: ") + std::strerror(errno));
    }

    // 2. Read what the waiting clients sent: hand on each complete head; close a head too long, a
    //    client gone, and one past its deadline. The kept ones move to the front, the rest are
    //    destroyed (closed, their leases given back). A head too long is answered and drained (4.).
    const Clock::time_point after = Clock::now();
    std::vector<Draining> refused;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < waiting.size(); ++i) {
      AdmittedConnection& c = waiting[i].connection;
      const Head head = polled[i + 1].revents != 0 ? ReadHead(c.socket.get(), c.received) : Head::kIncomplete;
      if (head == Head::kComplete) {
        hand_on(std::move(c));
        continue;
      }
      if (head == Head::kTooLong) {
        SendWithoutWaiting(c.socket.get(), TooLongAnswer(c.received));
        ::shutdown(c.socket.get(), SHUT_WR);
        refused.push_back(Draining{std::move(c.socket), std::move(c.lease), after + kRefusalDrainTime});
        continue;
      }
      if (head != Head::kIncomplete || after >= waiting[i].deadline) continue;
      if (kept != i) waiting[kept] = std::move(waiting[i]);
      ++kept;
    }
    const std::size_t waited = waiting.size();
    waiting.erase(waiting.begin() + static_cast<std::ptrdiff_t>(kept), waiting.end());

    // 4. Drain the refused connections; close each once its client closed or its drain ran out.
    kept = 0;
    for (std::size_t i = 0; i < draining.size(); ++i) {
      const bool more = polled[1 + waited + i].revents == 0 || Drain(draining[i]);
      if (!more || after >= draining[i].deadline) continue;
      if (kept != i) draining[kept] = std::move(draining[i]);
      ++kept;
    }
    draining.erase(draining.begin() + static_cast<std::ptrdiff_t>(kept), draining.end());
    for (Draining& d : refused) draining.push_back(std::move(d));

    // 5. Accept new connections: each takes a lease under the caps, or is closed at once.
    if ((polled[0].revents & POLLIN) == 0) continue;
    for (int n = 0; n < kAcceptsPerTurn; ++n) {
      auto accepted = AcceptOne(listener_.get());
      if (!accepted.ok()) {
        if (accepted.status().code() != Status::Code::kFailedPrecondition) return accepted.status();
        spdlog::warn("dashboard: {} (pausing new connections for {} ms)", accepted.status().message(),
                     kAcceptPause.count());
        accept_again = Clock::now() + kAcceptPause;
        break;
      }
      if (!accepted.value()) break;
      Accepted& a = *accepted.value();
      std::optional<ConnectionLimit::Lease> lease = limit_.TryAcquire(a.peer.address);
      if (!lease) continue;  // beyond the caps: a.socket closes here
      waiting.push_back(Waiting{AdmittedConnection{std::move(a.socket), std::move(a.peer), {}, std::move(*lease)},
                                Clock::now() + kRequestHeadDeadline});
    }
  }
  return Status::Ok();
}

}  // namespace chainlab
