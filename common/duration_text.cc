#include "common/duration_text.h"

#include <cmath>
#include <cstdint>

#include "common/compiler_warnings.h"

namespace chainlab {

// GCC 12's false -Wrestrict on a one-character literal joined to a string (common/compiler_warnings.h).
CHAINLAB_GCC12_FALSE_WRESTRICT_BEGIN
std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "unknown";
  if (seconds >= 9.2e18) return "unknown";  // beyond a 64-bit count of seconds
  const auto total = static_cast<std::int64_t>(seconds);
  struct Unit {
    std::int64_t seconds;
    const char* name;
  };
  static constexpr Unit kUnits[] = {{86400, "d"}, {3600, "h"}, {60, "min"}, {1, "s"}};
  for (std::size_t i = 0; i < std::size(kUnits); ++i) {
    const std::int64_t major = total / kUnits[i].seconds;
    if (major == 0 && kUnits[i].seconds > 1) continue;
    std::string out = std::to_string(major) + " " + kUnits[i].name;
    if (i + 1 < std::size(kUnits)) {
      const std::int64_t minor = total % kUnits[i].seconds / kUnits[i + 1].seconds;
      if (minor > 0) out += " " + std::to_string(minor) + " " + kUnits[i + 1].name;
    }
    return out;
  }
  return "0 s";
}
CHAINLAB_GCC12_FALSE_WRESTRICT_END

}  // namespace chainlab
