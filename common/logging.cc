#include "common/logging.h"

#include <unistd.h>

#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <mutex>

#include "common/stop_signal.h"

namespace chainlab {
namespace {

// How every line looks: spdlog's default logger is process-wide, and so is this, its one formatter's
// settings (set at start-up, read by each sink's formatter).
struct LineSettings {
  LogFormat format = LogFormat::kText;
  std::string component = "chainlab";
  bool show_pid_in_text = false;
};
LineSettings& Settings() {
  static LineSettings settings;
  return settings;
}

// The fields of the line being logged by this thread (LogInfoWithFields), or nullptr.
thread_local const LogFields* current_fields = nullptr;

void Append(spdlog::memory_buf_t& dest, std::string_view text) { dest.append(text.data(), text.data() + text.size()); }

// `text` as a JSON string, quotes included.
void AppendJsonString(spdlog::memory_buf_t& dest, std::string_view text) {
  dest.push_back('"');
  for (const char c : text) {
    switch (c) {
      case '"': Append(dest, "\\\""); break;
      case '\\': Append(dest, "\\\\"); break;
      case '\n': Append(dest, "\\n"); break;
      case '\r': Append(dest, "\\r"); break;
      case '\t': Append(dest, "\\t"); break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          Append(dest, escaped);
        } else {
          dest.push_back(c);
        }
    }
  }
  dest.push_back('"');
}

void AppendJsonValue(spdlog::memory_buf_t& dest, const LogValue& value) {
  if (const auto* i = std::get_if<std::int64_t>(&value)) {
    Append(dest, std::to_string(*i));
  } else if (const auto* d = std::get_if<double>(&value)) {
    if (std::isfinite(*d)) Append(dest, fmt::format("{}", *d));
    else Append(dest, "null");
  } else if (const auto* s = std::get_if<std::string>(&value)) {
    AppendJsonString(dest, *s);
  } else {
    Append(dest, std::get<bool>(value) ? "true" : "false");
  }
}

std::int64_t UnixMilliseconds(spdlog::log_clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
}

// Every line of every sink: text or JSON (LineSettings), the time in UTC.
class LineFormatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    const LineSettings& s = Settings();
    const std::string_view level(spdlog::level::to_string_view(msg.level).data(),
                                 spdlog::level::to_string_view(msg.level).size());
    const std::string_view message(msg.payload.data(), msg.payload.size());
    const std::string time = LogTime(UnixMilliseconds(msg.time));
    if (s.format == LogFormat::kText) {
      Append(dest, "[" + time + "] ");
      if (s.show_pid_in_text) Append(dest, "[" + s.component + " " + std::to_string(getpid()) + "] ");
      Append(dest, "[");
      Append(dest, level);
      Append(dest, "] ");
      Append(dest, message);
    } else {
      Append(dest, "{\"time\":\"" + time + "\",\"level\":");
      AppendJsonString(dest, level);
      Append(dest, ",\"component\":");
      AppendJsonString(dest, s.component);
      Append(dest, ",\"pid\":" + std::to_string(getpid()) + ",\"message\":");
      AppendJsonString(dest, message);
      if (current_fields) {
        for (const auto& [name, value] : *current_fields) {
          dest.push_back(',');
          AppendJsonString(dest, name);
          dest.push_back(':');
          AppendJsonValue(dest, value);
        }
      }
      dest.push_back('}');
    }
    Append(dest, "\n");
  }
  std::unique_ptr<spdlog::formatter> clone() const override { return std::make_unique<LineFormatter>(); }
};

// A file appended to, each line flushed as written; reopened by its path at the first line after a
// SIGHUP (HangUps() moved on), which the new file then begins with a line of its own.
class ReopeningFileSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  ReopeningFileSink(std::string path, std::FILE* file) : path_(std::move(path)), file_(file), hangups_(HangUps()) {}
  ~ReopeningFileSink() override {
    if (file_) std::fclose(file_);
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    if (HangUps() != hangups_) Reopen(msg);
    if (!file_) return;
    spdlog::memory_buf_t line;
    formatter_->format(msg, line);
    std::fwrite(line.data(), 1, line.size(), file_);
    std::fflush(file_);
  }
  void flush_() override {
    if (file_) std::fflush(file_);
  }

 private:
  void Reopen(const spdlog::details::log_msg& msg) {
    hangups_ = HangUps();
    std::FILE* reopened = std::fopen(path_.c_str(), "a");
    if (!reopened) {
      // The old file keeps the lines rather than losing them; stderr says why.
      std::fprintf(stderr, "chainlab: cannot reopen the log file %s after SIGHUP (%s): still writing the old one\n",
                   path_.c_str(), std::strerror(errno));
      return;
    }
    if (file_) std::fclose(file_);
    file_ = reopened;
    const std::string note = "log file " + path_ + " reopened (SIGHUP)";
    spdlog::details::log_msg reopened_msg(msg.time, spdlog::source_loc{}, msg.logger_name, spdlog::level::info,
                                          spdlog::string_view_t(note.data(), note.size()));
    spdlog::memory_buf_t line;
    formatter_->format(reopened_msg, line);
    std::fwrite(line.data(), 1, line.size(), file_);
  }

  const std::string path_;
  std::FILE* file_;
  unsigned hangups_;  // HangUps() when the file was (re)opened
};

std::shared_ptr<ReopeningFileSink> FileSink() {
  for (const spdlog::sink_ptr& sink : spdlog::default_logger()->sinks()) {
    if (auto file = std::dynamic_pointer_cast<ReopeningFileSink>(sink)) return file;
  }
  return nullptr;
}

}  // namespace

Result<LogFormat> ParseLogFormat(std::string_view text) {
  if (text == "text") return LogFormat::kText;
  if (text == "json") return LogFormat::kJson;
  return Status::InvalidArgument("--log-format " + std::string(text) + ": must be text or json");
}

std::string LogTime(std::int64_t unix_milliseconds) {
  const std::time_t seconds = static_cast<std::time_t>(unix_milliseconds / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buffer[40];
  const std::size_t n = std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%S", &tm);
  std::snprintf(buffer + n, sizeof buffer - n, ".%03dZ", static_cast<int>(unix_milliseconds % 1000));
  return buffer;
}

void InitLogging() {
  spdlog::set_default_logger(spdlog::stderr_logger_mt("chainlab"));
  spdlog::set_formatter(std::make_unique<LineFormatter>());
}

void SetLogFormat(LogFormat format) { Settings().format = format; }

void SetLogRole(const std::string& component, bool show_pid_in_text) {
  Settings().component = component;
  Settings().show_pid_in_text = show_pid_in_text;
}

Status LogToFile(const std::string& path) {
  if (FileSink()) return Status::FailedPrecondition("--log-file " + path + ": this process logs to a file already");
  std::FILE* file = std::fopen(path.c_str(), "a");
  if (!file) return Status::IoError("--log-file " + path + ": cannot open it for appending (" + std::strerror(errno) + ")");
  auto sink = std::make_shared<ReopeningFileSink>(path, file);
  sink->set_formatter(std::make_unique<LineFormatter>());
  auto logger = spdlog::default_logger();
  logger->sinks().push_back(std::move(sink));
  logger->flush_on(spdlog::level::trace);  // every line: a fork must not copy unwritten ones
  SetHangUpReopensLog(true);
  return Status::Ok();
}

void LogInfoWithFields(std::string_view message, const LogFields& fields) {
  current_fields = &fields;
  spdlog::info("{}", message);
  current_fields = nullptr;
}

}  // namespace chainlab
