// What `chainlab --version` and `chainlab worker --check` print about this chainlab and this machine:
// the release, the build type, the protocol and schema versions, the model fingerprint, and the
// numerics fingerprint this process computes (README, "Determinism") with the CPU and whether glibc's
// libm choice is pinned, and the bundle it runs from, if any (common/self_executable.h).
#pragma once

#include <string>

#include "common/status.h"

namespace chainlab {

// Several lines ending in a newline; `numerics` is this process's NumericsFingerprint() (its error,
// if it failed, is printed in its place), computed by the caller, which may need it again.
std::string VersionText(const Result<std::string>& numerics);

}  // namespace chainlab
