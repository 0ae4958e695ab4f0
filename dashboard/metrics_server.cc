#include "dashboard/metrics_server.h"

#include "dashboard/door.h"
#include "dashboard/http.h"
#include "dashboard/http_front.h"

namespace chainlab {
namespace {

// A scraper or two, and a health probe: a few threads answer all of them.
constexpr int kRequestThreads = 4;

void Send(httplib::Response& res, const HttpAnswer& answer) {
  res.status = answer.status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(answer.body, answer.content_type.c_str());
}

}  // namespace

struct MetricsServer::Impl {
  MetricsServerOptions options;
  FrontOptions front;
  HttpServer http;
  std::unique_ptr<Door> door;
};

MetricsServer::MetricsServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MetricsServer::~MetricsServer() = default;

Result<std::unique_ptr<MetricsServer>> MetricsServer::Create(MetricsServerOptions options) {
  auto impl = std::make_unique<Impl>();
  impl->options = std::move(options);
  impl->front = FrontOptions{"metrics endpoint", impl->options.bind, impl->options.token, /*token_cookie=*/false};
  if (Status s = RequireTokenOffLoopback(impl->front, "--metrics", "--metrics-token-file"); !s.ok()) return s;
  InstallFront(impl->front, impl->http);
  Impl* state = impl.get();
  impl->http.Get("/metrics", [state](const httplib::Request&, httplib::Response& res) {
    Send(res, state->options.metrics());
  });
  impl->http.Get("/healthz", [state](const httplib::Request&, httplib::Response& res) {
    Send(res, state->options.health());
  });
  impl->http.Get(R"(.*)", [](const httplib::Request& req, httplib::Response& res) {
    SendError(res, 404, "no " + req.path + " here: GET /metrics or /healthz");
  });
  auto door = Door::Listen(impl->options.bind);
  if (!door.ok()) return door.status();
  impl->door = std::move(door).value();
  return std::unique_ptr<MetricsServer>(new MetricsServer(std::move(impl)));
}

int MetricsServer::port() const { return impl_->door->port(); }

Status MetricsServer::Serve(const std::function<bool()>& stopping) {
  Status status = ServeBehindDoor(*impl_->door, impl_->http, kRequestThreads, stopping);
  if (!status.ok()) return Status::IoError("the metrics endpoint's listening socket failed: " + status.message());
  return Status::Ok();
}

}  // namespace chainlab
