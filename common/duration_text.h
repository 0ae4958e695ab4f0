// Durations in the units a person reads: the two largest units that are not zero, e.g. "602 d 3 h",
// "4 h 12 min", "7 min 5 s", "35 s". The one formatting of a duration that status, the master's
// progress line and the dashboard's text share.
#pragma once

#include <string>
#include <string_view>

#include "common/status.h"

namespace chainlab {

// `seconds` rounded down to whole seconds and written as its largest unit (d, h, min, s) and the
// next one, the second left out when it is 0 ("3 h", "2 d"); "0 s" below one second; "unknown" for a
// negative or non-finite value.
std::string FormatDuration(double seconds);

// A duration a person typed, in seconds: a number of seconds ("90", "2.5"), or numbers each with a
// unit, largest first or not ("30s", "10m", "10min", "2h", "1d", "1h30m"). Error (InvalidArgument,
// quoting the text) for anything else, a negative or non-finite value, or zero.
Result<double> ParseDuration(std::string_view text);

}  // namespace chainlab
