#include "common/host.h"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <thread>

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

}  // namespace chainlab
