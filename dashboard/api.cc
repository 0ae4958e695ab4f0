// The JSON endpoints of `chainlab dashboard` (docs/dashboard.md has one line for each).
#include <charconv>

#include "common/clock.h"
#include "dashboard/campaign_json.h"
#include "dashboard/server_impl.h"
#include "dashboard/variant_comparison.h"

namespace chainlab {
namespace {

using nlohmann::json;

constexpr int kMaxIdDigits = 9;  // run ids, seqs and ordinals fit an int

// A non-negative id: digits only, at most kMaxIdDigits; nullopt otherwise.
std::optional<std::int64_t> ParseId(const std::string& text) {
  if (text.empty() || text.size() > kMaxIdDigits) return std::nullopt;
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value < 0) return std::nullopt;
  return value;
}

// Refuses query parameters an endpoint does not take (a misspelt one must not be ignored).
bool OnlyParams(const httplib::Request& req, httplib::Response& res, std::initializer_list<const char*> allowed) {
  for (const auto& [name, value] : req.params) {
    bool known = name == "token";
    for (const char* a : allowed) known = known || name == a;
    if (!known) {
      SendError(res, 400, "unknown query parameter '" + name + "'");
      return false;
    }
    if (req.get_param_value_count(name) > 1) {
      SendError(res, 400, "query parameter '" + name + "' given more than once");
      return false;
    }
  }
  return true;
}

// Answers with the cached body of `key` while the database is unchanged, else with compute().
template <typename Compute>
void CachedJson(DashboardServer::Impl& impl, const std::string& key, httplib::Response& res, Compute&& compute) {
  auto version = impl.reader->DataVersion();
  if (!version.ok()) return SendError(res, 500, version.status().message());
  {
    std::lock_guard<std::mutex> lock(impl.cache_mutex);
    auto it = impl.cache.find(key);
    if (it != impl.cache.end() && it->second.version == version.value()) return SendJson(res, it->second.body);
  }
  Result<json> computed = compute();
  if (!computed.ok()) return SendError(res, 500, computed.status().message());
  std::string body = computed.value().dump();
  {
    std::lock_guard<std::mutex> lock(impl.cache_mutex);
    impl.cache[key] = {version.value(), body};
  }
  SendJson(res, body);
}

void ReplayEndpoint(DashboardServer::Impl& impl, const httplib::Request& req, httplib::Response& res) {
  if (!OnlyParams(req, res, {"run", "success", "lineage"})) return;
  if (!req.has_param("run")) return SendError(res, 400, "give run=ID and success=SEQ or lineage=ORDINAL");
  const auto run = ParseId(req.get_param_value("run"));
  if (!run) return SendError(res, 400, "run: '" + req.get_param_value("run") + "' is not a run id");
  const bool success = req.has_param("success");
  if (success == req.has_param("lineage"))
    return SendError(res, 400, "give exactly one of success=SEQ and lineage=ORDINAL");
  const std::string text = req.get_param_value(success ? "success" : "lineage");
  const auto number = ParseId(text);
  if (!number)
    return SendError(res, 400, std::string(success ? "success" : "lineage") + ": '" + text + "' is not a number >= 0");
  auto generation = impl.reader->GenerationOf(static_cast<int>(*run), success, *number);
  if (!generation.ok()) return SendError(res, 500, generation.status().message());
  const auto layout = impl.reader->layout();  // as GenerationOf read it
  if (*run >= layout->config.total_runs()) {
    return SendError(res, 404,
                     "no run " + std::to_string(*run) + " (the campaign has runs 0 to " +
                         std::to_string(layout->config.total_runs() - 1) + ")");
  }
  if (!generation.value()) {
    return SendError(res, 404,
                     "run " + std::to_string(*run) + " has no " + (success ? "success " : "lineage entry ") +
                         std::to_string(*number) + " (yet)");
  }
  ReplayKey key{static_cast<int>(*run), success, *number, *generation.value(), layout->version};
  ReplayState state = impl.replays->Request(key);
  switch (state.phase) {
    case ReplayState::Phase::kDone: return SendJson(res, state.result->dump());
    case ReplayState::Phase::kQueued:
      return SendJson(res, json{{"state", "queued"}, {"position", state.position}}.dump(), 202);
    case ReplayState::Phase::kRunning: return SendJson(res, json{{"state", "running"}}.dump(), 202);
    case ReplayState::Phase::kBusy: return SendError(res, 503, state.error);
    case ReplayState::Phase::kFailed: return SendError(res, 500, state.error);
  }
}

}  // namespace

void AddApiRoutes(DashboardServer::Impl& impl) {
  httplib::Server& http = impl.http;
  http.Get("/api/campaign", [&impl](const httplib::Request& req, httplib::Response& res) {
    if (!OnlyParams(req, res, {})) return;
    const double now = UnixSeconds();  // before the read, as it was
    auto snapshot = impl.reader->Snapshot(kRateWindowSeconds);
    if (!snapshot.ok()) return SendError(res, 500, snapshot.status().message());
    SendJson(res, CampaignJson(snapshot.value(), now).dump());
  });
  http.Get("/api/fig4", [&impl](const httplib::Request& req, httplib::Response& res) {
    if (!OnlyParams(req, res, {})) return;
    CachedJson(impl, "fig4", res, [&impl]() -> Result<json> {
      auto figures = impl.reader->Fig4Tables();
      if (!figures.ok()) return figures.status();
      return Fig4Json(figures.value());
    });
  });
  http.Get("/api/variants", [&impl](const httplib::Request& req, httplib::Response& res) {
    if (!OnlyParams(req, res, {})) return;
    CachedJson(impl, "variants", res, [&impl]() -> Result<json> {
      auto data = impl.reader->Variants();
      if (!data.ok()) return data.status();
      return VariantComparisonJson(data.value());
    });
  });
  http.Get("/api/runs", [&impl](const httplib::Request& req, httplib::Response& res) {
    if (!OnlyParams(req, res, {})) return;
    CachedJson(impl, "runs", res, [&impl]() -> Result<json> {
      auto runs = impl.reader->Runs();
      if (!runs.ok()) return runs.status();
      return RunsJson(runs.value());
    });
  });
  http.Get(R"(/api/runs/([^/]*))", [&impl](const httplib::Request& req, httplib::Response& res) {
    if (!OnlyParams(req, res, {})) return;
    const std::string text = req.matches[1];
    const auto id = ParseId(text);
    if (!id) return SendError(res, 400, "'" + text + "' is not a run id (a number >= 0)");
    auto run = impl.reader->Run(static_cast<int>(std::min<std::int64_t>(*id, INT32_MAX)));
    if (!run.ok()) return SendError(res, 500, run.status().message());
    if (!run.value()) {
      return SendError(res, 404,
                       "no run " + text + " (the campaign has runs 0 to " +
                           std::to_string(impl.reader->layout()->config.total_runs() - 1) + ")");
    }
    SendJson(res, RunJson(*run.value()).dump());
  });
  http.Get("/api/replay",
           [&impl](const httplib::Request& req, httplib::Response& res) { ReplayEndpoint(impl, req, res); });
  http.Get(R"(/api/model/([^/]*))", [&impl](const httplib::Request& req, httplib::Response& res) {
    if (!OnlyParams(req, res, {})) return;
    auto it = impl.options.models.find(req.matches[1]);
    if (it == impl.options.models.end()) {
      return SendError(res, 404, "no model '" + std::string(req.matches[1]) + "' (quadruped or hexapod)");
    }
    SendJson(res, it->second.dump());
  });
  http.Get(R"(/api/.*)", [](const httplib::Request& req, httplib::Response& res) {
    SendError(res, 404, "no endpoint " + req.path + " (docs/dashboard.md lists them)");
  });
}

}  // namespace chainlab
