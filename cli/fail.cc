#include "cli/fail.h"

#include <iostream>
#include <string>

#include "common/logging.h"

namespace chainlab {

int Fail(std::string_view command, std::string_view message) {
  const std::string line = "chainlab " + std::string(command) + ": error: " + std::string(message);
  std::cerr << line << "\n";
  LogToFileOnly(line);  // with --log-file, the log ends with why
  return kExitUsage;
}

}  // namespace chainlab
