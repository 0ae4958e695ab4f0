#include "cli/metrics_endpoint.h"

#include <atomic>
#include <mutex>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "common/clock.h"
#include "common/version.h"
#include "dashboard/metrics_server.h"
#include "master/metrics_text.h"
#include "store/store.h"

namespace chainlab {
namespace {

// The recorded verification is read again when a scrape comes this long after the last read.
constexpr double kRecordedRereadSeconds = 1.0;

}  // namespace

struct MetricsEndpoint::Impl {
  std::string db;
  std::mutex mutex;  // guards the snapshot and the rate (the loop's Publish waits only for a copy)
  std::optional<MasterMetrics> latest;
  EvaluationRate rate;
  std::mutex reader_mutex;        // guards the reader and what it read
  std::unique_ptr<Store> reader;  // read-only, opened at the first scrape: the workers table's verification counts
  RecordedVerification recorded;
  double recorded_at = -1e300;
  std::unique_ptr<MetricsServer> server;
  std::atomic<bool> stopping{false};
  std::thread thread;

  // What the database records now (read again at most once every kRecordedRereadSeconds).
  Result<RecordedVerification> Recorded(double now) {
    std::lock_guard<std::mutex> lock(reader_mutex);
    if (now - recorded_at < kRecordedRereadSeconds) return recorded;
    if (!reader) {
      auto opened = Store::Open(db, Store::Access::kReadOnly);
      if (!opened.ok()) return opened.status();
      reader = std::move(opened).value();
    }
    auto totals = reader->WorkerTotals();
    if (!totals.ok()) return totals.status();
    recorded = {totals.value().verified, totals.value().self_confirmed, totals.value().disagreements,
                static_cast<std::int64_t>(totals.value().cut_off.size())};
    recorded_at = now;
    return recorded;
  }

  HttpAnswer Metrics() {
    const double now = UnixSeconds();
    auto verification = Recorded(now);
    if (!verification.ok()) {
      return {500, "text/plain; charset=utf-8", "cannot read the database: " + verification.status().message() + "\n"};
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (!latest) return {503, "text/plain; charset=utf-8", "the master's loop has not reported yet\n"};
    return {200, "text/plain; version=0.0.4; charset=utf-8",
            FormatPrometheus(*latest, verification.value(), rate.PerSecond(), HealthOf(&*latest, now),
                             kChainlabVersion)};
  }

  HttpAnswer Healthz() {
    std::lock_guard<std::mutex> lock(mutex);
    const Health health = HealthOf(latest ? &*latest : nullptr, UnixSeconds());
    return {health.healthy ? 200 : 503, "text/plain; charset=utf-8",
            (health.healthy ? "ok: " : "unhealthy: ") + health.reason + "\n"};
  }
};

MetricsEndpoint::MetricsEndpoint(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

MetricsEndpoint::~MetricsEndpoint() {
  impl_->stopping = true;
  if (impl_->thread.joinable()) impl_->thread.join();
}

Result<std::unique_ptr<MetricsEndpoint>> MetricsEndpoint::Start(const std::string& address,
                                                                const std::string& token_file, const std::string& db) {
  auto bind = ParseBindAddress(address);
  if (!bind.ok()) return Status::InvalidArgument("--metrics: " + bind.status().message());
  if (address.find(':') == std::string::npos) {
    return Status::InvalidArgument("--metrics " + address + ": give HOST:PORT, e.g. 127.0.0.1:9464 (0: any free port)");
  }
  auto impl = std::make_unique<Impl>();
  MetricsServerOptions options;
  options.bind = bind.value();
  if (!token_file.empty()) {
    auto token = ReadTokenFile(token_file);
    if (!token.ok()) return Status::InvalidArgument("--metrics-token-file: " + token.status().message());
    options.token = token.value();
  }
  impl->db = db;
  Impl* state = impl.get();
  options.metrics = [state] { return state->Metrics(); };
  options.health = [state] { return state->Healthz(); };
  auto server = MetricsServer::Create(std::move(options));
  if (!server.ok()) return server.status();
  impl->server = std::move(server).value();
  const int port = impl->server->port();
  impl->thread = std::thread([state] {
    Status served = state->server->Serve([state] { return state->stopping.load(); });
    if (!served.ok()) spdlog::error("{}", served.message());
  });
  spdlog::info("metrics: http://{}:{}/metrics and /healthz (Prometheus text format; docs/metrics.md)",
               bind.value().host.find(':') != std::string::npos ? "[" + bind.value().host + "]" : bind.value().host,
               port);
  return std::unique_ptr<MetricsEndpoint>(new MetricsEndpoint(std::move(impl)));
}

void MetricsEndpoint::Publish(const MasterMetrics& metrics) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->latest = metrics;
  impl_->rate.Add(metrics.at_unix, metrics.evaluations);
}

int MetricsEndpoint::port() const { return impl_->server->port(); }

}  // namespace chainlab
