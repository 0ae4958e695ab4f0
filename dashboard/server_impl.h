// The dashboard server's state, shared by server.cc (the checks every request passes, static
// files, serving) and api.cc (the JSON endpoints). Internal to dashboard/.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

#include "dashboard/access.h"
#include "dashboard/door.h"
#include "dashboard/http.h"
#include "dashboard/http_front.h"
#include "dashboard/replay_service.h"
#include "dashboard/server.h"
#include "store/campaign_reader.h"

namespace chainlab {

struct DashboardServer::Impl {
  DashboardOptions options;
  std::unique_ptr<CampaignReader> reader;
  std::unique_ptr<ReplayService> replays;
  std::map<std::string, StaticFile> files;
  FrontOptions front;                       // the checks every request passes (dashboard/http_front.h)
  HttpServer http;                          // the routes; given its connections by the door
  std::unique_ptr<Door> door;               // the public port (dashboard/door.h)
  std::atomic<bool> stop_requested{false};  // Stop()

  // Answers computed from the database, kept while its data_version is unchanged.
  struct Cached {
    std::int64_t version = -1;
    std::string body;
  };
  std::mutex cache_mutex;
  std::map<std::string, Cached> cache;
};

// A JSON answer with status 200 (or `status`).
void SendJson(httplib::Response& res, const std::string& body, int status = 200);

// Registers the /api/ endpoints (api.cc).
void AddApiRoutes(DashboardServer::Impl& impl);

}  // namespace chainlab
