#include "worker/ode_runtime.h"

#include <ode/ode.h>

#include <cstdarg>
#include <cstdio>
#include <mutex>

namespace chainlab {
namespace {

// The log of the evaluation running on this thread; set only by ScopedOdeMessageLog.
thread_local OdeMessageLog* current_log = nullptr;

std::string Format(int number, const char* message, va_list ap) {
  char buffer[512];
  std::vsnprintf(buffer, sizeof buffer, message, ap);
  return "ODE " + std::to_string(number) + ": " + buffer;
}

void ThrowOnError(int number, const char* message, va_list ap) { throw OdeFatalError(Format(number, message, ap)); }

void LogMessage(int number, const char* message, va_list ap) {
  if (current_log == nullptr) return;
  if (current_log->count++ == 0) current_log->first = Format(number, message, ap);
}

}  // namespace

Status InitOde() {
  static std::once_flag once;
  static Status status;
  std::call_once(once, [] {
    dSetErrorHandler(ThrowOnError);
    dSetDebugHandler(ThrowOnError);
    dSetMessageHandler(LogMessage);
    if (!dInitODE2(0)) {
      status = Status::Internal("dInitODE2 failed");
      return;
    }
    if (!dCheckConfiguration("ODE_double_precision")) {
      status = Status::FailedPrecondition(std::string("ODE is not built with double precision (") +
                                          dGetConfiguration() + "); chainlab needs Debian's double-precision libode");
    }
  });
  // ODE keeps collision data per thread: every thread that builds worlds needs its own.
  thread_local bool thread_ready = false;
  if (status.ok() && !thread_ready) {
    if (!dAllocateODEDataForThread(dAllocateMaskAll)) return Status::Internal("dAllocateODEDataForThread failed");
    thread_ready = true;
  }
  return status;
}

ScopedOdeMessageLog::ScopedOdeMessageLog(OdeMessageLog* log) : previous_(current_log) { current_log = log; }

ScopedOdeMessageLog::~ScopedOdeMessageLog() { current_log = previous_; }

}  // namespace chainlab
