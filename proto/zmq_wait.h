// Waiting on a ZeroMQ socket without letting a signal end the process: zmq_poll fails with EINTR
// when SIGINT or SIGTERM arrives, which cppzmq turns into an exception; here it is a plain "nothing
// to read", so that the caller's loop sees its stop flag and shuts down cleanly.
#pragma once

#include <cerrno>
#include <chrono>
#include <vector>

#include <zmq.hpp>

namespace chainlab {

// True if `socket` has a message to read within `timeout`; false on timeout or an interrupting
// signal. Other ZeroMQ errors throw zmq::error_t as usual.
inline bool WaitReadable(zmq::socket_t& socket, std::chrono::milliseconds timeout) {
  zmq_pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
  const int rc = zmq_poll(&item, 1, static_cast<long>(timeout.count()));
  if (rc < 0) {
    if (zmq_errno() == EINTR) return false;
    throw zmq::error_t();
  }
  return (item.revents & ZMQ_POLLIN) != 0;
}

// The same for several sockets: one flag per socket in `sockets`, true if it has a message to
// read; all false on timeout or an interrupting signal. A null entry is never readable.
inline std::vector<bool> WaitReadable(const std::vector<zmq::socket_t*>& sockets, std::chrono::milliseconds timeout) {
  std::vector<zmq_pollitem_t> items;
  std::vector<std::size_t> index;  // items[i] polls sockets[index[i]]
  for (std::size_t i = 0; i < sockets.size(); ++i) {
    if (sockets[i] == nullptr) continue;
    items.push_back({sockets[i]->handle(), 0, ZMQ_POLLIN, 0});
    index.push_back(i);
  }
  std::vector<bool> readable(sockets.size(), false);
  const int rc = zmq_poll(items.data(), static_cast<int>(items.size()), static_cast<long>(timeout.count()));
  if (rc < 0) {
    if (zmq_errno() == EINTR) return readable;
    throw zmq::error_t();
  }
  for (std::size_t i = 0; i < items.size(); ++i) readable[index[i]] = (items[i].revents & ZMQ_POLLIN) != 0;
  return readable;
}

}  // namespace chainlab
