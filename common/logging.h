// The one log set-up of every chainlab process: spdlog's default logger writes to stderr (stdout
// holds only what a command prints: summaries, JSON, hashes), each line stamped with the time, the
// process's role when it has one ("worker 1234", "worker supervisor 1200") and the level.
#pragma once

#include <string>

namespace chainlab {

// Makes the default logger a stderr logger with the pattern below. Call once, first thing in main.
void InitLogging();

// Sets the role shown in every later line of this process: "[time] [role] [level] message"; an
// empty role gives "[time] [level] message" (the master's lines).
void SetLogRole(const std::string& role);

}  // namespace chainlab
