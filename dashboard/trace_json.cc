#include "dashboard/trace_json.h"

#include <charconv>
#include <cmath>
#include <map>
#include <string_view>
#include <vector>

namespace chainlab {
namespace {

constexpr const char* kPoseSuffixes[] = {"_x", "_y", "_z", "_qw", "_qx", "_qy", "_qz"};

std::vector<std::string_view> SplitCommas(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

std::vector<std::string_view> Lines(const std::string& text) {
  std::vector<std::string_view> lines;
  std::string_view rest(text);
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    std::string_view line = rest.substr(0, end);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!line.empty()) lines.push_back(line);
    if (end == std::string_view::npos) break;
    rest.remove_prefix(end + 1);
  }
  return lines;
}

bool ParseDouble(std::string_view field, double* value) {
  const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), *value);
  return error == std::errc() && end == field.data() + field.size() && std::isfinite(*value);
}

double Round(double v) {
  static const double scale = std::pow(10.0, kTraceDecimals);
  return std::round(v * scale) / scale;
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() > suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

Result<nlohmann::json> TraceCsvToJson(const std::string& csv, const std::string& what, int max_rows) {
  const std::vector<std::string_view> lines = Lines(csv);
  if (lines.empty()) return Status::InvalidArgument(what + ": empty trace (no header)");
  const std::vector<std::string_view> header = SplitCommas(lines[0]);
  std::map<std::string, int, std::less<>> column;
  for (int i = 0; i < static_cast<int>(header.size()); ++i) column[std::string(header[i])] = i;

  // The columns: step, the sensors, and every body that has a full pose.
  auto index = [&](std::string_view name) -> int {
    auto it = column.find(name);
    return it == column.end() ? -1 : it->second;
  };
  const int step_column = index("step");
  if (step_column < 0) return Status::InvalidArgument(what + ": no 'step' column");
  const int time_column = index("time");
  if (time_column < 0) return Status::InvalidArgument(what + ": no 'time' column");
  std::vector<int> sensor_columns;
  for (const char* sensor : kTraceSensors) {
    const int c = index(sensor);
    if (c < 0) return Status::InvalidArgument(what + ": no '" + sensor + "' column");
    sensor_columns.push_back(c);
  }
  std::vector<std::pair<std::string, std::vector<int>>> bodies;
  for (std::string_view name : header) {
    if (!EndsWith(name, "_x") || name.substr(0, 8) == "desired_") continue;
    const std::string body(name.substr(0, name.size() - 2));
    std::vector<int> pose;
    for (const char* suffix : kPoseSuffixes) {
      const int c = index(body + suffix);
      if (c < 0) return Status::InvalidArgument(what + ": body '" + body + "' has no '" + body + suffix + "' column");
      pose.push_back(c);
    }
    bodies.emplace_back(body, std::move(pose));
  }
  if (bodies.empty()) return Status::InvalidArgument(what + ": no body poses (no <body>_x columns)");
  std::vector<std::pair<std::string, int>> feet;  // contact_<foot> columns (worker/evaluate.h)
  for (int i = 0; i < static_cast<int>(header.size()); ++i) {
    if (header[i].substr(0, 8) == "contact_") feet.emplace_back(std::string(header[i].substr(8)), i);
  }

  // The rows: every stride-th and the last.
  const int rows = static_cast<int>(lines.size()) - 1;
  const int stride = rows <= max_rows ? 1 : (rows + max_rows - 1) / max_rows;
  nlohmann::json steps = nlohmann::json::array(), times = nlohmann::json::array();
  std::vector<nlohmann::json> sensors(sensor_columns.size(), nlohmann::json::array());
  std::vector<nlohmann::json> poses(bodies.size(), nlohmann::json::array());
  std::vector<nlohmann::json> contacts(feet.size(), nlohmann::json::array());
  for (int r = 0; r < rows; ++r) {
    if (r % stride != 0 && r != rows - 1) continue;
    const std::vector<std::string_view> fields = SplitCommas(lines[r + 1]);
    if (fields.size() != header.size()) {
      return Status::InvalidArgument(what + ": row " + std::to_string(r + 1) + " has " + std::to_string(fields.size()) +
                                     " fields, the header " + std::to_string(header.size()));
    }
    auto number = [&](int c, double* v) -> Status {
      if (ParseDouble(fields[c], v)) return Status::Ok();
      return Status::InvalidArgument(what + ": row " + std::to_string(r + 1) + ", column '" + std::string(header[c]) +
                                     "': '" + std::string(fields[c]) + "' is not a finite number");
    };
    double v = 0;
    if (Status s = number(step_column, &v); !s.ok()) return s;
    steps.push_back(static_cast<int>(v));
    if (Status s = number(time_column, &v); !s.ok()) return s;
    times.push_back(Round(v));
    for (std::size_t i = 0; i < sensor_columns.size(); ++i) {
      if (Status s = number(sensor_columns[i], &v); !s.ok()) return s;
      sensors[i].push_back(Round(v));
    }
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      for (int c : bodies[b].second) {
        if (Status s = number(c, &v); !s.ok()) return s;
        poses[b].push_back(Round(v));
      }
    }
    for (std::size_t f = 0; f < feet.size(); ++f) {
      if (Status s = number(feet[f].second, &v); !s.ok()) return s;
      contacts[f].push_back(v > 0.5 ? 1 : 0);
    }
  }
  nlohmann::json out;
  out["rows"] = steps.size();
  out["stride"] = stride;
  out["step"] = std::move(steps);
  out["time"] = std::move(times);
  nlohmann::json& sensor_json = out["sensors"];
  for (std::size_t i = 0; i < sensor_columns.size(); ++i) sensor_json[kTraceSensors[i]] = std::move(sensors[i]);
  nlohmann::json& body_json = out["bodies"];
  for (std::size_t b = 0; b < bodies.size(); ++b) body_json[bodies[b].first] = std::move(poses[b]);
  nlohmann::json& foot_json = out["feet"];
  foot_json = nlohmann::json::array();
  nlohmann::json& contact_json = out["contacts"];
  contact_json = nlohmann::json::object();
  for (std::size_t f = 0; f < feet.size(); ++f) {
    foot_json.push_back(feet[f].first);
    contact_json[feet[f].first] = std::move(contacts[f]);
  }
  return out;
}

}  // namespace chainlab
