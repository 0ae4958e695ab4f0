// How a command reports an error: one line on stderr, "chainlab COMMAND: error: MESSAGE", and the
// exit status for bad input.
#pragma once

#include <string_view>

namespace chainlab {

inline constexpr int kExitUsage = 2;  // bad flags, files, keys, configs or databases

// Prints the error line (also to the --log-file, common/logging.h LogToFileOnly) and returns kExitUsage.
int Fail(std::string_view command, std::string_view message);

}  // namespace chainlab
