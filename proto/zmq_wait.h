// Waiting on a ZeroMQ socket without letting a signal end the process: zmq_poll fails with EINTR
// when SIGINT or SIGTERM arrives, which cppzmq turns into an exception; here it is a plain "nothing
// to read", so that the caller's loop sees its stop flag and shuts down cleanly.
#pragma once

#include <cerrno>
#include <chrono>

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

}  // namespace chainlab
