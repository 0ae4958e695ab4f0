// What stands in front of every HTTP endpoint of chainlab (the dashboard, docs/dashboard.md; the
// master's `--metrics`, docs/metrics.md): the checks every request passes before it is routed, the
// handlers for the library's own answers, and serving the connections the door lets in
// (dashboard/door.h) on a pool of request threads. One set of rules for both, so that a metrics
// port off loopback is guarded exactly as the dashboard's is.
//
// The checks: GET or HEAD only; a target (path and query) of at most kMaxTargetLength bytes; on a
// loopback bind, a Host header naming a loopback address (DNS rebinding); with a token, the token
// (constant-time). A refused request gets a 4xx answer with a JSON body {"error": "...", "status": N}.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "common/status.h"
#include "dashboard/access.h"
#include "dashboard/door.h"
#include "dashboard/http.h"

namespace chainlab {

inline constexpr std::size_t kMaxTargetLength = 2048;  // bytes of path and query string

struct FrontOptions {
  std::string name;                   // what the answers call it: "dashboard", "metrics endpoint"
  BindAddress bind;                   // as bound (its host decides the Host check)
  std::optional<std::string> token;   // required on every request when set
  bool token_cookie = false;          // a first ?token= becomes a cookie (a browser's page)
};

// The JSON error answer: {"error": message, "status": status}.
void SendError(httplib::Response& res, int status, const std::string& message);

// Refuses a non-loopback bind without a token, with an error naming the bind flag (`bind_flag`, e.g.
// "--bind") and the flag that gives a token (`token_flag`).
Status RequireTokenOffLoopback(const FrontOptions& front, const std::string& bind_flag, const std::string& token_flag);

// Registers the checks above as `http`'s pre-routing handler, and JSON bodies for the library's own
// error answers and for exceptions. REQUIRES: `front` outlives `http`.
void InstallFront(const FrontOptions& front, HttpServer& http);

// Serves the connections `door` lets in, each answered by `http` on one of `threads` request threads,
// until stopping() (looked at at least every 100 ms). Error if the listening socket fails.
Status ServeBehindDoor(Door& door, HttpServer& http, int threads, const std::function<bool()>& stopping);

}  // namespace chainlab
