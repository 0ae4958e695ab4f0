// The one log set-up of every chainlab process: spdlog's default logger writes to stderr (stdout
// holds only what a command prints: summaries, JSON, hashes), each line stamped with the time, the
// process's role when it has one ("worker 1234", "worker supervisor 1200") and the level.
#pragma once

#include <string>
#include <string_view>

#include "common/status.h"

namespace chainlab {

// Makes the default logger a stderr logger with the pattern below. Call once, first thing in main.
void InitLogging();

// Sets the role shown in every later line of this process: "[time] [role] [level] message"; an
// empty role gives "[time] [level] message" (the master's lines).
void SetLogRole(const std::string& role);

// Also appends every later log line to the file `path` (created if missing, never truncated: the
// lines of every session of a campaign, of the master and its workers alike, follow each other),
// each line flushed as written, so processes forked later (a worker's evaluators) share the file
// without duplicating buffered lines. stderr keeps its lines. Error (naming the path and errno's
// text) if the file cannot be opened for appending; a second call is an error too.
// REQUIRES: no role set yet (the file's lines get the role of the next SetLogRole).
Status LogToFile(const std::string& path);

// Writes `line` (an error a command prints to stderr itself, e.g. cli/fail.h) to the log file of
// LogToFile as an error line; nothing without one.
void LogToFileOnly(std::string_view line);

}  // namespace chainlab
