// `--metrics HOST:PORT` of `run` and `master` (docs/metrics.md): the master's loop publishes a
// snapshot every second (master/metrics.h) into this, and an HTTP server on its own thread
// (dashboard/metrics_server.h) answers GET /metrics in the Prometheus text format
// (master/metrics_text.h) and GET /healthz (200 while the loop turns and the store commits, 503
// otherwise). What the database records of verification is read at each scrape (at most once a
// second) through a read-only connection of its own. Loopback unless a token file is given, as for
// the dashboard.
#pragma once

#include <memory>
#include <string>

#include "common/status.h"
#include "master/metrics.h"

namespace chainlab {

class MetricsEndpoint final : public MetricsSink {
 public:
  // Binds `address` ("HOST:PORT", port 0 for any free one) and starts serving, reading `db` (opened
  // read-only at the first scrape: it may not exist yet). Errors, before anything is served: a bad
  // address or token file, a port in use, a non-loopback address without a token.
  static Result<std::unique_ptr<MetricsEndpoint>> Start(const std::string& address, const std::string& token_file,
                                                        const std::string& db);
  // Stops serving (bounded: the server looks at its stop flag every 100 ms) and joins its thread.
  ~MetricsEndpoint() override;

  void Publish(const MasterMetrics& metrics) override;
  // The port bound.
  int port() const;

  struct Impl;

 private:
  explicit MetricsEndpoint(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace chainlab
