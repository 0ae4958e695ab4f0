// The CURVE flags of `chainlab master` (--curve-key, alias --curve-secret; --allow) and `chainlab
// worker` (--curve-key, --server-public), read in one way: both flags of a pair or neither; libzmq must
// have CURVE; the key pair file is read and a permission problem warned about (not refused); every
// error names the flag and the file (docs/security.md).
#pragma once

#include <optional>
#include <string>

#include "common/status.h"
#include "proto/curve_keys.h"

namespace chainlab {

// The master's keys: nullopt if neither path is given.
Result<std::optional<CurveServerKeys>> LoadCurveServerKeys(const std::string& curve_secret, const std::string& allow);

// A worker's keys: nullopt if neither path is given.
Result<std::optional<CurveClientKeys>> LoadCurveClientKeys(const std::string& curve_key,
                                                           const std::string& server_public);

}  // namespace chainlab
