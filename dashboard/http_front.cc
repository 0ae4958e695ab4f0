#include "dashboard/http_front.h"

#include <chrono>
#include <memory>

#include <nlohmann/json.hpp>

#include "common/net_address.h"
#include "dashboard/admitted_stream.h"

namespace chainlab {
namespace {

using namespace std::chrono_literals;

constexpr std::size_t kMaxPayload = 1024;  // bytes of a request body (only GETs are served)
// How long a request thread waits for a client to take the next part of its answer, and for all of
// it from the moment the door let the connection in.
constexpr std::chrono::milliseconds kSocketWait = 10s;
constexpr std::chrono::milliseconds kAnswerDeadline = 30s;

void AddSecurityHeaders(httplib::Response& res) {
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  res.set_header("X-Frame-Options", "DENY");
  res.set_header(
      "Content-Security-Policy",
      "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'; frame-ancestors 'none'");
}

httplib::Server::HandlerResponse CheckRequest(const FrontOptions& front, const httplib::Request& req,
                                              httplib::Response& res) {
  using R = httplib::Server::HandlerResponse;
  AddSecurityHeaders(res);
  if (req.target.size() > kMaxTargetLength) {
    SendError(res, 414,
              "the request's path and query have " + std::to_string(req.target.size()) + " bytes; at most " +
                  std::to_string(kMaxTargetLength));
    return R::Handled;
  }
  if (req.method != "GET" && req.method != "HEAD") {
    res.set_header("Allow", "GET, HEAD");
    SendError(res, 405, "the " + front.name + " only reads: " + req.method + " is not allowed");
    return R::Handled;
  }
  if (IsLoopbackHost(front.bind.host) && !IsLoopbackHost(SplitHostPort(req.get_header_value("Host")).host)) {
    SendError(res, 403, "Host '" + req.get_header_value("Host") + "' is not this loopback " + front.name + "'s");
    return R::Handled;
  }
  if (front.token) {
    const std::string given = RequestToken(req.get_header_value("Authorization"), req.get_header_value("Cookie"),
                                           front.token_cookie ? req.get_param_value("token") : std::string());
    if (given.empty() || !ConstantTimeEquals(given, *front.token)) {
      res.set_header("WWW-Authenticate", "Bearer");
      SendError(res, 401,
                given.empty() ? "this " + front.name + " needs its token: " +
                                    (front.token_cookie ? "open the link with ?token=... once, or send " : "send ") +
                                    "'Authorization: Bearer TOKEN'"
                              : "wrong token");
      return R::Handled;
    }
    // The first visit's ?token= becomes a cookie, so that the page's scripts and requests carry it.
    if (front.token_cookie && req.has_param("token")) {
      res.set_header("Set-Cookie",
                     std::string(kTokenCookie) + "=" + *front.token + "; Path=/; HttpOnly; SameSite=Strict");
    }
  }
  return R::Unhandled;
}

// Answers the one request of a connection the door let in; the connection closes when the last
// reference to it goes.
void Answer(HttpServer& http, AdmittedConnection& connection, AdmittedStream::Clock::time_point admitted,
            const std::function<bool()>& stopping) {
  AdmittedStream stream(connection, kSocketWait, admitted + kAnswerDeadline, stopping);
  http.ServeOne(stream);
}

}  // namespace

void SendError(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(nlohmann::json{{"error", message}, {"status", status}}.dump(), "application/json");
}

Status RequireTokenOffLoopback(const FrontOptions& front, const std::string& bind_flag, const std::string& token_flag) {
  if (IsLoopbackHost(front.bind.host) || front.token) return Status::Ok();
  return Status::FailedPrecondition(bind_flag + " " + front.bind.host + " is reachable from other machines: give " + token_flag +
                                    " FILE (the token every request must carry), or bind a loopback address such "
                                    "as 127.0.0.1");
}

void InstallFront(const FrontOptions& front, HttpServer& http) {
  http.set_payload_max_length(kMaxPayload);
  http.set_pre_routing_handler(
      [&front](const httplib::Request& req, httplib::Response& res) { return CheckRequest(front, req, res); });
  // Answers the library makes itself (e.g. 414 for a request line over its limit, 400) get a JSON body.
  http.set_error_handler(httplib::Server::HandlerWithResponse(
      [](const httplib::Request&, httplib::Response& res) -> httplib::Server::HandlerResponse {
        if (res.body.empty()) {
          SendError(res, res.status, res.status == 414 ? "the request line is too long" : "bad request");
        }
        return httplib::Server::HandlerResponse::Handled;
      }));
  http.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    SendError(res, 500, "internal error");
  });
}

Status ServeBehindDoor(Door& door, HttpServer& http, int threads, const std::function<bool()>& stopping) {
  // The door lets a connection in once its head is complete; a request thread answers it.
  httplib::ThreadPool request_threads(static_cast<std::size_t>(threads));
  Status status = door.Serve(stopping, [&](AdmittedConnection connection) {
    auto shared = std::make_shared<AdmittedConnection>(std::move(connection));
    const auto admitted = AdmittedStream::Clock::now();
    request_threads.enqueue([&http, shared, admitted, &stopping] { Answer(http, *shared, admitted, stopping); });
  });
  request_threads.shutdown();  // answers what was let in (each bounded by kAnswerDeadline, and by stopping)
  return status;
}

}  // namespace chainlab
