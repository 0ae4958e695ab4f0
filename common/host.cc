#include "common/host.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/net_address.h"
#include "common/text.h"

namespace chainlab {

std::string HostName() {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) return "unknown-host";
  return host;
}

int DefaultProcessCount() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::string CpuDescription() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model, flags;
  while (std::getline(cpuinfo, line) && (model.empty() || flags.empty())) {
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key(TrimSpace(line.substr(0, colon)));
    const std::string value(TrimSpace(line.substr(colon + 1)));
    if (key == "model name" && model.empty()) model = value;
    if (key == "flags" && flags.empty()) flags = " " + value + " ";
  }
  if (model.empty() && flags.empty()) return "unknown CPU";
  std::string features;
  for (const char* feature : {"fma", "fma4", "avx", "avx2", "avx512f"}) {
    if (flags.find(std::string(" ") + feature + " ") == std::string::npos) continue;
    features += features.empty() ? "" : " ";
    features += feature;
  }
  return (model.empty() ? std::string("unknown model") : model) + " (" + (features.empty() ? "no FMA or AVX" : features) +
         ")";
}

Result<std::set<std::string>> OwnAddresses() {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return Status::IoError(std::string("getifaddrs: ") + std::strerror(errno));
  std::set<std::string> out;
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr == nullptr) continue;
    char text[INET6_ADDRSTRLEN] = {0};
    const int family = a->ifa_addr->sa_family;
    const void* bytes = nullptr;
    if (family == AF_INET) bytes = &reinterpret_cast<const sockaddr_in*>(a->ifa_addr)->sin_addr;
    if (family == AF_INET6) bytes = &reinterpret_cast<const sockaddr_in6*>(a->ifa_addr)->sin6_addr;
    if (bytes != nullptr && inet_ntop(family, bytes, text, sizeof text) != nullptr) out.insert(CanonicalAddress(text));
  }
  freeifaddrs(list);
  return out;
}

}  // namespace chainlab
