#include "common/logging.h"

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

namespace chainlab {

void InitLogging() {
  spdlog::set_default_logger(spdlog::stderr_logger_mt("chainlab"));
  SetLogRole("");
}

void SetLogRole(const std::string& role) {
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] " + (role.empty() ? std::string() : "[" + role + "] ") + "[%l] %v");
}

}  // namespace chainlab
