#include "common/logging.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace chainlab {
namespace {

// The file sink LogToFile added to the default logger, or nullptr.
std::shared_ptr<spdlog::sinks::basic_file_sink_mt> FileSink() {
  for (const spdlog::sink_ptr& sink : spdlog::default_logger()->sinks()) {
    if (auto file = std::dynamic_pointer_cast<spdlog::sinks::basic_file_sink_mt>(sink)) return file;
  }
  return nullptr;
}

// The pattern of every line: "[time] [role] [level] message", no [role] when it is empty.
std::string PatternFor(const std::string& role) {
  return "[%Y-%m-%d %H:%M:%S.%e] " + (role.empty() ? std::string() : "[" + role + "] ") + "[%l] %v";
}

}  // namespace

void InitLogging() {
  spdlog::set_default_logger(spdlog::stderr_logger_mt("chainlab"));
  SetLogRole("");
}

void SetLogRole(const std::string& role) {
  spdlog::set_pattern(PatternFor(role));
}

Status LogToFile(const std::string& path) {
  if (FileSink()) return Status::FailedPrecondition("--log-file " + path + ": this process logs to a file already");
  // spdlog throws where it cannot open; the errno of an fopen of our own names the cause.
  if (std::FILE* f = std::fopen(path.c_str(), "a")) {
    std::fclose(f);
  } else {
    return Status::IoError("--log-file " + path + ": cannot open it for appending (" + std::strerror(errno) + ")");
  }
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> sink;
  try {
    sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, /*truncate=*/false);
  } catch (const spdlog::spdlog_ex& e) {
    return Status::IoError("--log-file " + path + ": " + e.what());
  }
  auto logger = spdlog::default_logger();
  sink->set_pattern(PatternFor(""));  // a role set later (SetLogRole) applies to every sink
  logger->sinks().push_back(std::move(sink));
  logger->flush_on(spdlog::level::trace);  // every line: a fork must not copy unwritten ones
  return Status::Ok();
}

void LogToFileOnly(std::string_view line) {
  if (auto sink = FileSink()) {
    spdlog::details::log_msg msg(spdlog::default_logger()->name(), spdlog::level::err,
                                 spdlog::string_view_t(line.data(), line.size()));
    sink->log(msg);
    sink->flush();
  }
}

}  // namespace chainlab
