// Facts about the machine a process runs on, asked in one place: its host name (for worker ids
// and logs), how many evaluator processes to start by default (one per core), and its CPU (for the
// messages about numerics, README "Determinism").
#pragma once

#include <set>
#include <string>

#include "common/status.h"

namespace chainlab {

// gethostname(), or "unknown-host" if it fails.
std::string HostName();

// The number of cores (std::thread::hardware_concurrency()), at least 1.
int DefaultProcessCount();

// The CPU's model name and the features that decide glibc's libm choice, from /proc/cpuinfo, e.g.
// "AMD EPYC (fma avx avx2 avx512f)"; "unknown CPU" if it cannot be read.
std::string CpuDescription();

// The IP addresses of this machine's interfaces, loopback ones included (getifaddrs), each as
// CanonicalAddress (common/net_address.h) writes it; an error if they cannot be read.
Result<std::set<std::string>> OwnAddresses();

}  // namespace chainlab
