// cpp-httplib (Debian's libcpp-httplib-dev) for the dashboard, without the `_res` macro of
// <resolv.h> (which httplib.h includes): Eigen, included by the campaign's and store's headers, names parameters
// `_res`, and the macro turns them into calls.
#pragma once

#include <httplib.h>
#undef _res

namespace chainlab {

// An httplib::Server that is given its connections instead of accepting them: the dashboard's door
// (dashboard/door.h) accepts, and a request thread calls ServeOne with the connection as a Stream
// (dashboard/admitted_stream.h). Its own bind/listen functions are not used. ServeOne uses
// httplib::Server's protected process_request (cpp-httplib 0.11's signature: an upgrade that changes
// it fails to compile here, not silently).
class HttpServer : public httplib::Server {
 public:
  // Reads one request from `stream`, answers it through the handlers registered on this server
  // (pre-routing checks, routes, error handler) and asks the client to close ("Connection: close":
  // no second request is read from a connection). False if the client went away before a request
  // line came or the answer could not be written. Thread-safe once every handler is registered.
  bool ServeOne(httplib::Stream& stream) {
    bool connection_closed = false;
    return process_request(stream, /*close_connection=*/true, connection_closed, nullptr);
  }
};

}  // namespace chainlab
