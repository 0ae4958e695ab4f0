#include "common/host.h"

#include <unistd.h>

#include <algorithm>
#include <thread>

namespace chainlab {

std::string HostName() {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) return "unknown-host";
  return host;
}

int DefaultProcessCount() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

}  // namespace chainlab
