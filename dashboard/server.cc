#include "dashboard/server.h"

#include <spdlog/spdlog.h>

#include <memory>

#include "common/net_address.h"
#include "dashboard/admitted_stream.h"
#include "dashboard/server_impl.h"

namespace chainlab {
namespace {

using namespace std::chrono_literals;

constexpr std::size_t kMaxPayload = 1024;  // bytes of a request body (only GETs are served)
// Threads that answer the requests the door lets in (dashboard/door.h): twice one address's cap,
// so that one address can hold at most half of them.
constexpr int kRequestThreads = 2 * kConnectionsPerAddress;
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

// The checks every request passes before it is routed; Handled (with a 4xx answer) stops it.
httplib::Server::HandlerResponse CheckRequest(DashboardServer::Impl& impl, const httplib::Request& req,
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
    SendError(res, 405, "the dashboard only reads: " + req.method + " is not allowed");
    return R::Handled;
  }
  if (IsLoopbackHost(impl.options.bind.host) && !IsLoopbackHost(SplitHostPort(req.get_header_value("Host")).host)) {
    SendError(res, 403, "Host '" + req.get_header_value("Host") + "' is not this loopback dashboard's");
    return R::Handled;
  }
  if (impl.options.token) {
    const std::string given = RequestToken(req.get_header_value("Authorization"), req.get_header_value("Cookie"),
                                           req.get_param_value("token"));
    if (given.empty() || !ConstantTimeEquals(given, *impl.options.token)) {
      res.set_header("WWW-Authenticate", "Bearer");
      SendError(res, 401,
                given.empty() ? "this dashboard needs its token: open the link with ?token=... once, or "
                                "send 'Authorization: Bearer TOKEN'"
                              : "wrong token");
      return R::Handled;
    }
    // The first visit's ?token= becomes a cookie, so that the page's scripts and requests carry it.
    if (req.has_param("token")) {
      res.set_header("Set-Cookie",
                     std::string(kTokenCookie) + "=" + *impl.options.token + "; Path=/; HttpOnly; SameSite=Strict");
    }
  }
  return R::Unhandled;
}

void AddStaticRoutes(DashboardServer::Impl& impl) {
  impl.http.Get(R"(.*)", [&impl](const httplib::Request& req, httplib::Response& res) {
    auto it = impl.files.find(req.path);
    if (it == impl.files.end()) return SendError(res, 404, "no file " + req.path);
    res.set_header("Cache-Control", "no-cache");
    res.set_content(it->second.content, it->second.content_type.c_str());
  });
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

void SendJson(httplib::Response& res, const std::string& body, int status) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body, "application/json");
}

DashboardServer::DashboardServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

DashboardServer::~DashboardServer() {
  impl_->stop_requested = true;
  impl_->replays.reset();  // stops running replays before the rest goes
}

Result<std::unique_ptr<DashboardServer>> DashboardServer::Create(DashboardOptions options) {
  if (!IsLoopbackHost(options.bind.host) && !options.token) {
    return Status::FailedPrecondition("--bind " + options.bind.host +
                                      " is reachable from other machines: give --token-file FILE (the token every "
                                      "request must carry), or bind a loopback address such as 127.0.0.1");
  }
  auto impl = std::make_unique<Impl>();
  impl->options = std::move(options);
  DashboardOptions& o = impl->options;
  auto reader = CampaignReader::Open(o.db);
  if (!reader.ok()) return reader.status();
  impl->reader = std::move(reader).value();
  auto files = StaticFiles(o.web_dir, o.three_dir);
  if (!files.ok()) return files.status();
  impl->files = std::move(files).value();
  impl->replays = std::make_unique<ReplayService>(
      ReplayServiceOptions{o.chainlab, o.db, o.scratch_dir, 2, 16, 16, std::chrono::seconds(o.replay_seconds)});

  HttpServer& http = impl->http;
  http.set_payload_max_length(kMaxPayload);
  Impl* state = impl.get();
  http.set_pre_routing_handler(
      [state](const httplib::Request& req, httplib::Response& res) { return CheckRequest(*state, req, res); });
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
  AddApiRoutes(*impl);
  AddStaticRoutes(*impl);

  auto door = Door::Listen(o.bind);
  if (!door.ok()) return door.status();
  impl->door = std::move(door).value();
  return std::unique_ptr<DashboardServer>(new DashboardServer(std::move(impl)));
}

int DashboardServer::port() const { return impl_->door->port(); }

Status DashboardServer::Serve(const std::atomic<bool>& stop) {
  const std::function<bool()> stopping = [&] { return stop.load() || impl_->stop_requested.load(); };
  // The door lets a connection in once its head is complete; a request thread answers it.
  httplib::ThreadPool request_threads(kRequestThreads);
  Status status = impl_->door->Serve(stopping, [&](AdmittedConnection connection) {
    auto shared = std::make_shared<AdmittedConnection>(std::move(connection));
    const auto admitted = AdmittedStream::Clock::now();
    request_threads.enqueue([this, shared, admitted, &stopping] { Answer(impl_->http, *shared, admitted, stopping); });
  });
  request_threads.shutdown();  // answers what was let in (each bounded by kAnswerDeadline, and by stopping)
  if (!status.ok()) return Status::IoError("the dashboard's listening socket failed: " + status.message());
  return Status::Ok();
}

void DashboardServer::Stop() { impl_->stop_requested = true; }

}  // namespace chainlab
