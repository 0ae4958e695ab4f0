// Reading a whole file into memory, as an error value at the I/O boundary.
#pragma once

#include <string>

#include "common/status.h"

namespace chainlab {

// The bytes of the file at `path`; an I/O error naming the path and the reason if it cannot be
// opened or read. (Size limits are the caller's: see proto/curve_keys.cc.)
Result<std::string> ReadFileText(const std::string& path);

}  // namespace chainlab
