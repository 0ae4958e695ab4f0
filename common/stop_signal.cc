#include "common/stop_signal.h"

#include <signal.h>

namespace chainlab {
namespace {

// Lock-free atomics: safe to touch from a signal handler.
std::atomic<bool> stop_requested{false};
std::atomic<bool> hangup_reopens{false};
std::atomic<unsigned> hangups{0};
std::atomic<pid_t> hangup_forward{0};

void OnStopSignal(int) { stop_requested.store(true); }

void OnHangUp(int) {
  if (!hangup_reopens.load()) {
    stop_requested.store(true);
    return;
  }
  hangups.fetch_add(1);
  if (const pid_t pid = hangup_forward.load(); pid > 0) kill(pid, SIGHUP);  // async-signal-safe
}

}  // namespace

const std::atomic<bool>& InstallStopSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  struct sigaction hangup {};
  hangup.sa_handler = OnHangUp;
  sigemptyset(&hangup.sa_mask);
  sigaction(SIGHUP, &hangup, nullptr);
  return stop_requested;
}

const std::atomic<bool>& StopRequested() { return stop_requested; }

void SetHangUpReopensLog(bool reopens) { hangup_reopens.store(reopens); }

unsigned HangUps() { return hangups.load(); }

void ForwardHangUpTo(pid_t pid) { hangup_forward.store(pid); }

}  // namespace chainlab
