// The per-step trace CSV that `chainlab replay --trace` writes (worker/evaluate.cc WriteTraceCsv;
// columns in analysis/trace_csv.py) turned into the JSON the dashboard's replay view plays:
//
//   {"rows": n, "stride": s, "step": [...], "time": [...] (s),
//    "sensors": {"touch_left": [...], ..., "distance_back": [...]},
//    "bodies": {"main_body": [x, y, z, qw, qx, qy, qz, x, y, ...], ..., "target": [...]},
//    "feet": ["lower_leg_front_left", ...] (in model order: JSON objects have none),
//    "contacts": {"lower_leg_front_left": [1, 1, 0, ...], ...}}  (each foot down or not: the gait figure;
//                 [] and {} for a trace written before the contact_<foot> columns)
//
// one entry per kept row (every `stride`-th row, so that at most `max_rows` are kept; the last row
// always), numbers rounded to `kTraceDecimals` decimals (0.1 mm, 1e-4 for sensors and quaternions).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "common/status.h"

namespace chainlab {

inline constexpr int kTraceDecimals = 4;
inline constexpr int kTraceMaxRows = 6000;  // 30 s of simulated time at every step

// The sensor columns of the trace, in the rulings' order (docs/model.md "Sensors").
inline constexpr const char* kTraceSensors[] = {"touch_left",     "touch_right",   "distance_left",
                                                "distance_right", "claw_rotation", "distance_back"};

// Parses the CSV text `csv` (its header first). Errors name `what` (e.g. the file) and the problem:
// no header, a missing sensor or step column, a body with an incomplete pose, a row of the wrong
// width, a field that is not a number.
Result<nlohmann::json> TraceCsvToJson(const std::string& csv, const std::string& what, int max_rows = kTraceMaxRows);

}  // namespace chainlab
