// The HTTP side of the master's `--metrics HOST:PORT` (docs/metrics.md): GET /metrics answers the
// Prometheus text format, GET /healthz 200 or 503, from callbacks that know the campaign (the server
// knows nothing of it: cli/metrics_endpoint.h gives them). Behind the dashboard's door and checks
// (dashboard/http_front.h): loopback unless told otherwise, and then only with a token.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "common/status.h"
#include "dashboard/access.h"

namespace chainlab {

// One answer: its status, its Content-Type and its body.
struct HttpAnswer {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

struct MetricsServerOptions {
  BindAddress bind;                        // loopback unless a token is given
  std::optional<std::string> token;        // required on every request when set ("Authorization: Bearer")
  std::function<HttpAnswer()> metrics;     // GET /metrics
  std::function<HttpAnswer()> health;      // GET /healthz
};

class MetricsServer {
 public:
  // Binds the address (a port in use is an error here). Refuses a non-loopback bind without a token.
  static Result<std::unique_ptr<MetricsServer>> Create(MetricsServerOptions options);
  ~MetricsServer();
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;

  // The port bound (the one chosen when the bind asked for port 0).
  int port() const;
  // Serves until stopping() is true. Error if the listening socket fails.
  Status Serve(const std::function<bool()>& stopping);

  struct Impl;

 private:
  explicit MetricsServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace chainlab
