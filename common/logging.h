// The one log set-up of every chainlab process: spdlog's default logger writes to stderr (stdout
// holds only what a command prints: summaries, JSON, hashes) and, with LogToFile, to a file too.
// Every line, on every sink, has the time in UTC with its zone, the process's role when it has one
// and the level (docs/logs.md):
//   text: "[2026-12-24T21:22:37.700Z] [worker 31059] [info] joined campaign 'small' at tcp://..."
//   json: {"time":"2026-12-24T21:22:37.700Z","level":"info","component":"worker","pid":31059,
//          "message":"joined campaign 'small' at tcp://...", ...the line's fields}
// A log file is reopened by its path after a SIGHUP (logrotate's habit; common/stop_signal.h), at
// the next line, which it then begins with a line saying so.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "common/status.h"

namespace chainlab {

enum class LogFormat { kText, kJson };

// "text" or "json"; an error naming the text otherwise.
Result<LogFormat> ParseLogFormat(std::string_view text);

// Makes the default logger a stderr logger, text lines, component "chainlab". Call once, first
// thing in main.
void InitLogging();

// Every later line of this process, on every sink, in `format`.
void SetLogFormat(LogFormat format);

// The process's part in every later line: `component` ("master", "worker", "worker supervisor";
// JSON's "component"), and in text lines "[component PID]" when show_pid_in_text (an evaluator or
// a supervisor; the master's text lines carry no role: "[time] [level] message").
void SetLogRole(const std::string& component, bool show_pid_in_text);

// Also appends every later log line to the file `path` (created if missing, never truncated: the
// lines of every session of a campaign, of the master and its workers alike, follow each other),
// each line flushed as written, so processes forked later (a worker's evaluators) share the file
// without duplicating buffered lines. stderr keeps its lines. From now on SIGHUP reopens the file
// (common/stop_signal.h SetHangUpReopensLog) instead of stopping the process. Error (naming the
// path and errno's text) if the file cannot be opened for appending; a second call is an error too.
Status LogToFile(const std::string& path);

// A value of a structured line's field.
using LogValue = std::variant<std::int64_t, double, std::string, bool>;
using LogFields = std::vector<std::pair<std::string, LogValue>>;

// Logs `message` at info level with `fields`, which JSON lines carry as members of their own
// (text lines show the message alone).
void LogInfoWithFields(std::string_view message, const LogFields& fields);

// The time of a log line, UTC, to the millisecond: "2026-12-24T21:22:37.700Z".
std::string LogTime(std::int64_t unix_milliseconds);

}  // namespace chainlab
