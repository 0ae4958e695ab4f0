// `chainlab dashboard`'s HTTP server (cpp-httplib): the JSON API of docs/dashboard.md over a
// campaign database opened read-only (store/campaign_reader.h), the page's static files,
// and replays (dashboard/replay_service.h). No endpoint writes anything.
//
// Every request is checked before it is routed (dashboard/http_front.h): GET or HEAD only; a target
// (path and query) of at most kMaxTargetLength bytes; with a token, the token (constant-time); on a
// loopback bind, a Host header naming a loopback address (so that a web page elsewhere cannot reach
// it through DNS rebinding). A bad request gets a 4xx answer with a JSON body {"error": "...", "status": N}.
//
// Before that, every connection passes the door (dashboard/door.h): it is let in only once it has
// sent its complete request head, within a short deadline, and one address holds only a few
// connections at once. Each connection carries one request (the answer says "Connection: close").
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "common/status.h"
#include "dashboard/access.h"
#include "dashboard/http_front.h"

namespace chainlab {

struct DashboardOptions {
  std::string db;
  BindAddress bind;
  std::optional<std::string> token;              // required on every request when set
  std::string web_dir;                           // index.html, app.js, style.css
  std::string three_dir;                         // Debian's libjs-three: three.min.js, examples/js/
  std::map<std::string, nlohmann::json> models;  // morphology name -> `chainlab model` JSON
  std::string chainlab;                          // the executable that runs `chainlab replay`
  std::string scratch_dir;                       // for the replays' trace files
  int replay_seconds = 120;                      // a replay's time limit
};

class DashboardServer {
 public:
  // Opens the database (refusing a missing, foreign, corrupt or newer one), finds the static files,
  // and binds the address (a port in use is an error here, before anything is served). Refuses a
  // non-loopback bind without a token.
  static Result<std::unique_ptr<DashboardServer>> Create(DashboardOptions options);
  ~DashboardServer();
  DashboardServer(const DashboardServer&) = delete;
  DashboardServer& operator=(const DashboardServer&) = delete;

  // The port bound (the one chosen when the bind asked for port 0).
  int port() const;
  // Serves until Stop() is called (from another thread) or the stop flag is set. Error if the
  // listening socket fails.
  Status Serve(const std::atomic<bool>& stop);
  void Stop();

  struct Impl;

 private:
  explicit DashboardServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace chainlab
