// Facts about the machine a process runs on, asked in one place: its host name (for worker ids
// and logs) and how many evaluator processes to start by default (one per core).
#pragma once

#include <string>

namespace chainlab {

// gethostname(), or "unknown-host" if it fails.
std::string HostName();

// The number of cores (std::thread::hardware_concurrency()), at least 1.
int DefaultProcessCount();

}  // namespace chainlab
