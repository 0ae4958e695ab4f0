#include "common/duration_text.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "common/compiler_warnings.h"

namespace chainlab {

// GCC 12's false -Wrestrict on a one-character literal joined to a string (common/compiler_warnings.h),
// in both functions (`"'" + std::string(text)` in ParseDuration).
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

Result<double> ParseDuration(std::string_view text) {
  const auto bad = [&] {
    return Status::InvalidArgument("'" + std::string(text) +
                                   "' is not a duration: give seconds, or numbers with units s, m (or min), h, d, "
                                   "e.g. 90, 30m, 1h30m");
  };
  struct Unit {
    std::string_view name;
    double seconds;
  };
  static constexpr Unit kUnits[] = {{"min", 60}, {"s", 1}, {"m", 60}, {"h", 3600}, {"d", 86400}};
  const std::string whole(text);
  double total = 0;
  std::size_t at = 0;
  bool any = false;
  while (at < whole.size()) {
    if (!std::isdigit(static_cast<unsigned char>(whole[at])) && whole[at] != '.') return bad();
    char* end = nullptr;
    const double number = std::strtod(whole.c_str() + at, &end);
    const std::size_t used = static_cast<std::size_t>(end - (whole.c_str() + at));
    if (used == 0) return bad();
    at += used;
    double unit = 0;
    if (at == whole.size() && !any) {
      unit = 1;  // a bare number: seconds
    } else {
      for (const Unit& u : kUnits) {
        if (whole.compare(at, u.name.size(), u.name) == 0) {
          unit = u.seconds;
          at += u.name.size();
          break;
        }
      }
      if (unit == 0) return bad();
    }
    total += number * unit;
    any = true;
  }
  if (!any || !std::isfinite(total) || total <= 0) return bad();
  return total;
}

CHAINLAB_GCC12_FALSE_WRESTRICT_END

}  // namespace chainlab
