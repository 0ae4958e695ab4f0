#include "dashboard/access.h"

#include <charconv>
#include <filesystem>
#include <fstream>

#include "common/net_address.h"
#include "common/read_file.h"
#include "common/text.h"

namespace chainlab {

Result<BindAddress> ParseBindAddress(std::string_view text) {
  const std::string quoted = "--bind '" + std::string(text) + "'";
  const HostPort address = SplitHostPort(text);
  if (!address.problem.empty()) return Status::InvalidArgument(quoted + ": " + address.problem);
  if (address.port && address.port->empty()) return Status::InvalidArgument(quoted + ": empty port");
  BindAddress bind;
  bind.host = address.host;
  if (bind.host.empty()) return Status::InvalidArgument(quoted + ": no host (e.g. 127.0.0.1:8080)");
  if (address.port) {
    const std::string& port = *address.port;
    int value = -1;
    const auto [end, error] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (error != std::errc() || end != port.data() + port.size() || value < 0 || value > 65535) {
      return Status::InvalidArgument(quoted + ": the port must be a number from 0 to 65535");
    }
    bind.port = value;
  }
  return bind;
}

Result<std::string> ReadTokenFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::NotFound("--token-file '" + path + "': cannot read it");
  std::string line;
  std::getline(in, line, '\n');
  const std::string token(TrimSpace(line));
  if (token.empty())
    return Status::InvalidArgument("--token-file '" + path + "': empty (write the token on its first line)");
  if (token.size() < kMinTokenLength || token.size() > kMaxTokenLength) {
    return Status::InvalidArgument("--token-file '" + path + "': the token must have " +
                                   std::to_string(kMinTokenLength) + " to " + std::to_string(kMaxTokenLength) +
                                   " characters (it has " + std::to_string(token.size()) +
                                   "; e.g. head -c 24 /dev/urandom | base64)");
  }
  for (char c : token) {
    if (c < 0x21 || c > 0x7e) {
      return Status::InvalidArgument("--token-file '" + path + "': the token may hold only printable ASCII, no spaces");
    }
  }
  return token;
}

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  // Compare every byte of the longer string, folding length and content differences together.
  const std::size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= x ^ y;
  }
  return diff == 0;
}

std::string RequestToken(std::string_view authorization, std::string_view cookie_header, std::string_view query_token) {
  constexpr std::string_view kBearer = "Bearer ";
  if (authorization.substr(0, kBearer.size()) == kBearer)
    return std::string(TrimSpace(authorization.substr(kBearer.size())));
  // Cookie: a=1; chainlab_token=T; b=2
  const std::string name = std::string(kTokenCookie) + "=";
  std::string_view rest = cookie_header;
  while (!rest.empty()) {
    const std::size_t semi = rest.find(';');
    const std::string_view part = TrimSpace(rest.substr(0, semi));
    if (part.substr(0, name.size()) == name) return std::string(part.substr(name.size()));
    if (semi == std::string_view::npos) break;
    rest.remove_prefix(semi + 1);
  }
  return std::string(query_token);
}

Result<std::map<std::string, StaticFile>> StaticFiles(const std::string& web_dir, const std::string& three_dir) {
  namespace fs = std::filesystem;
  std::map<std::string, StaticFile> files{
      {"/", {web_dir + "/index.html", "text/html; charset=utf-8", {}}},
      {"/index.html", {web_dir + "/index.html", "text/html; charset=utf-8", {}}},
      {"/app.js", {web_dir + "/app.js", "text/javascript; charset=utf-8", {}}},
      {"/style.css", {web_dir + "/style.css", "text/css; charset=utf-8", {}}},
      {"/charts.js", {web_dir + "/charts.js", "text/javascript; charset=utf-8", {}}},
      {"/replay.js", {web_dir + "/replay.js", "text/javascript; charset=utf-8", {}}},
      {"/three.min.js", {three_dir + "/three.min.js", "text/javascript; charset=utf-8", {}}},
      {"/OrbitControls.js",
       {three_dir + "/examples/js/controls/OrbitControls.js", "text/javascript; charset=utf-8", {}}},
  };
  std::string missing;
  for (const auto& [url, file] : files) {
    std::error_code ec;
    if (!fs::is_regular_file(file.path, ec)) missing += (missing.empty() ? "" : ", ") + file.path;
  }
  if (!missing.empty()) return Status::NotFound("the dashboard's files are missing: " + missing);
  for (auto& [url, file] : files) {
    Result<std::string> content = ReadFileText(file.path);
    if (!content.ok()) return content.status();
    file.content = std::move(content).value();
  }
  return files;
}

}  // namespace chainlab
