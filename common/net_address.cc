#include "common/net_address.h"

#include <arpa/inet.h>
#include <netinet/in.h>

#include <cstring>

#include "common/compiler_warnings.h"

namespace chainlab {

HostPort SplitHostPort(std::string_view text) {
  HostPort out;
  if (!text.empty() && text.front() == '[') {
    const std::size_t close = text.find(']');
    if (close == std::string_view::npos) {
      out.host = std::string(text);
      out.problem = "'[' without ']'";
      return out;
    }
    out.host = std::string(text.substr(1, close - 1));
    const std::string_view rest = text.substr(close + 1);
    if (!rest.empty()) {
      if (rest.front() != ':') {
        out.problem = "expected ':PORT' after ']'";
        return out;
      }
      out.port = std::string(rest.substr(1));
    }
    return out;
  }
  const std::size_t colon = text.find(':');
  out.host = std::string(text.substr(0, colon));
  if (colon == std::string_view::npos) return out;
  if (text.rfind(':') != colon) {
    out.problem = "write an IPv6 address in brackets, e.g. [::1]:8080";
    return out;
  }
  out.port = std::string(text.substr(colon + 1));
  return out;
}

// GCC 12's false -Wrestrict on a one-character literal joined to a string (common/compiler_warnings.h).
CHAINLAB_GCC12_FALSE_WRESTRICT_BEGIN
std::string BracketedHost(std::string_view host) {
  return host.find(':') != std::string_view::npos ? "[" + std::string(host) + "]" : std::string(host);
}
CHAINLAB_GCC12_FALSE_WRESTRICT_END

std::string MachineOfAddress(std::string_view peer_address, const std::set<std::string>& own_addresses) {
  if (peer_address.empty() || IsLoopbackHost(peer_address)) return kOwnMachine;
  if (!own_addresses.empty() && own_addresses.count(CanonicalAddress(peer_address)) > 0) return kOwnMachine;
  return std::string(peer_address);
}

std::string CanonicalAddress(std::string_view address) {
  const std::string text(address);
  char out[INET6_ADDRSTRLEN] = {0};
  in_addr v4{};
  if (inet_pton(AF_INET, text.c_str(), &v4) == 1) return inet_ntop(AF_INET, &v4, out, sizeof out);
  in6_addr v6{};
  if (inet_pton(AF_INET6, text.c_str(), &v6) != 1) return text;
  if (IN6_IS_ADDR_V4MAPPED(&v6)) {
    std::memcpy(&v4, &v6.s6_addr[12], sizeof v4);
    return inet_ntop(AF_INET, &v4, out, sizeof out);
  }
  return inet_ntop(AF_INET6, &v6, out, sizeof out);
}

bool IsLoopbackHost(std::string_view host) {
  if (host == "localhost") return true;
  const std::string text(host);
  in_addr v4{};
  if (inet_pton(AF_INET, text.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, text.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6);
  return false;
}

bool IsLoopbackEndpoint(std::string_view endpoint) {
  // By prefix, as docs/security.md lists them: ZeroMQ resolves the host itself (tcp://127.1:5555 is
  // 127.0.0.1 to it, though not to inet_pton), so the text is matched, not parsed.
  for (std::string_view prefix : {"tcp://127.", "tcp://localhost:", "tcp://[::1]:", "ipc://", "inproc://"}) {
    if (endpoint.substr(0, prefix.size()) == prefix) return true;
  }
  return false;
}

}  // namespace chainlab
