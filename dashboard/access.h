// Who may talk to the dashboard, and which files it serves: the bind address (loopback unless told
// otherwise), the token a non-loopback dashboard requires on every request, and the fixed list of
// static files (nothing outside it is ever read, so no path can reach another file).
#pragma once

#include <map>
#include <string>
#include <string_view>

#include "common/status.h"

namespace chainlab {

inline constexpr int kDefaultDashboardPort = 8080;
inline constexpr std::size_t kMinTokenLength = 16;  // characters of a token file
inline constexpr std::size_t kMaxTokenLength = 4096;
inline constexpr const char* kTokenCookie = "chainlab_token";

struct BindAddress {
  std::string host;                  // an IPv4 or IPv6 address or "localhost"; IPv6 without brackets
  int port = kDefaultDashboardPort;  // 0: any free port
};

// "HOST:PORT", "[IPv6]:PORT" or "HOST" (port 8080). Error naming the text for an empty host, a
// port that is not a number in 0..65535, or an IPv6 address without brackets.
Result<BindAddress> ParseBindAddress(std::string_view text);

// The token in file `path`: its first line, without surrounding white space. Errors name the file:
// unreadable, empty, shorter than kMinTokenLength or longer than kMaxTokenLength characters, or
// holding characters outside printable ASCII.
Result<std::string> ReadTokenFile(const std::string& path);

// a == b in time that depends only on the lengths (no early exit on the first differing byte).
bool ConstantTimeEquals(std::string_view a, std::string_view b);

// The token a request carries: "Authorization: Bearer T", else the cookie kTokenCookie, else the
// query parameter "token" (the first visit's link); empty if none.
std::string RequestToken(std::string_view authorization, std::string_view cookie_header, std::string_view query_token);

// A static file the dashboard serves: where it is, its Content-Type and its bytes (read once, at
// start-up).
struct StaticFile {
  std::string path;
  std::string content_type;
  std::string content;
};

// The URL paths of the page (/, /index.html, /app.js, /charts.js, /replay.js, /style.css) in `web_dir` and of three.js
// (/three.min.js, /OrbitControls.js) in `three_dir`, each with its contents. Errors name every file that
// is missing, or the first that cannot be read.
Result<std::map<std::string, StaticFile>> StaticFiles(const std::string& web_dir, const std::string& three_dir);

}  // namespace chainlab
