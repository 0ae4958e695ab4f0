#include "common/stop_signal.h"

#include <signal.h>

namespace chainlab {
namespace {

std::atomic<bool> stop_requested{false};
void OnStopSignal(int) { stop_requested.store(true); }

}  // namespace

const std::atomic<bool>& InstallStopSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  return stop_requested;
}

const std::atomic<bool>& StopRequested() { return stop_requested; }

}  // namespace chainlab
