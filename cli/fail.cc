#include "cli/fail.h"

#include <string>

#include <spdlog/spdlog.h>

namespace chainlab {
namespace {

void PrintError(std::string_view command, std::string_view message) {
  // A log line: on stderr, and with --log-file the file ends with why.
  spdlog::error("chainlab {}: error: {}", command, message);
}

}  // namespace

int ExitCodeFor(const Status& status) {
  return status.code() == Status::Code::kDataLoss ? kExitDamaged : kExitUsage;
}

int Fail(std::string_view command, std::string_view message) {
  PrintError(command, message);
  return kExitUsage;
}

int Fail(std::string_view command, const Status& status) {
  PrintError(command, status.message());
  return ExitCodeFor(status);
}

int FailRunning(std::string_view command, std::string_view message) {
  PrintError(command, message);
  return kExitFailed;
}

}  // namespace chainlab
