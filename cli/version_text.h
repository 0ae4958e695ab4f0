// What `chainlab --version` and `chainlab worker --check` print about this chainlab and this machine:
// the release, the build type, the protocol and schema versions, the model fingerprint, and the
// numerics fingerprint this process computes (README, "Determinism") with the CPU and whether glibc's
// libm choice is pinned.
#pragma once

#include <string>

namespace chainlab {

// Several lines ending in a newline. Simulates the numerics reference (tens of milliseconds); if that
// fails the line says why.
std::string VersionText();

}  // namespace chainlab
