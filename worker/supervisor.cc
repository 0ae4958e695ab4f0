#include "worker/supervisor.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <thread>

#include <spdlog/spdlog.h>

#include "common/host.h"
#include "common/logging.h"
#include "common/stop_signal.h"
#include "common/subprocess.h"
#include "worker/evaluator_peer.h"

namespace chainlab {
namespace {

// Restart back-off: 100 ms doubled per consecutive death of the same evaluator, at most 10 s.
constexpr int kRestartDelayMs = 100;
constexpr int kRestartDelayMaxMs = 10000;

Result<pid_t> StartEvaluator(const SupervisorOptions& o, int index) {
  return SpawnFunction([&o, index] {
    InstallStopSignalHandlers();
    EvaluatorOptions e;
    e.endpoint = o.endpoint;
    e.worker_id = HostName() + ":" + std::to_string(getpid()) + "/" + std::to_string(index);
    e.group = HostName() + ":" + std::to_string(getppid());
    e.null_evaluator = o.null_evaluator;
    e.capacity = o.null_evaluator ? o.null_capacity : 1;
    e.heartbeat_ms = o.heartbeat_ms;
    e.master_timeout_ms = o.master_timeout_ms;
    e.curve = o.curve;
    e.exit_when_complete = o.exit_when_complete;
    SetLogRole("worker " + std::to_string(getpid()));
    return RunEvaluator(e, StopRequested());
  });
}

}  // namespace

int Supervise(const SupervisorOptions& o) {
  InstallStopSignalHandlers();
  SetLogRole("worker supervisor " + std::to_string(getpid()));
  std::map<pid_t, int> children;  // pid -> evaluator index
  std::map<int, int> restarts;    // index -> consecutive quick deaths
  for (int i = 0; i < o.processes; ++i) {
    auto pid = StartEvaluator(o, i);
    if (!pid.ok()) {
      spdlog::error("cannot start evaluator process {}: {}", i, pid.status().message());
      continue;
    }
    children[pid.value()] = i;
  }
  spdlog::info("{} evaluator process(es) connecting to {} ({})", children.size(), o.endpoint,
               o.curve ? "CURVE, worker key " + o.curve->public_z85 : std::string("plaintext"));
  bool forwarded = false;
  int refused = 0;
  while (!children.empty()) {
    if (StopRequested().load() && !forwarded) {
      spdlog::info("stopping: each evaluator finishes the evaluation in hand");
      for (const auto& [pid, index] : children) kill(pid, SIGTERM);
      forwarded = true;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    auto it = children.find(pid);
    if (it == children.end()) continue;
    const int index = it->second;
    children.erase(it);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (StopRequested().load()) continue;
    if (code == kEvaluatorDone) {
      spdlog::info("evaluator {}: the campaign is complete", index);
      continue;
    }
    if (code == kEvaluatorRefused || code == kEvaluatorFailed) {
      spdlog::error("evaluator {} exited with code {}: not restarting it", index, code);
      if (code == kEvaluatorRefused) ++refused;
      continue;
    }
    const int delay_ms = std::min(kRestartDelayMs << std::min(restarts[index]++, 6), kRestartDelayMaxMs);
    spdlog::warn("evaluator {} (pid {}) died ({}); restarting in {} ms", index, pid,
                 WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) : "exit " + std::to_string(code),
                 delay_ms);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    auto replacement = StartEvaluator(o, index);
    if (replacement.ok()) children[replacement.value()] = index;
    else spdlog::error("cannot restart evaluator {}: {}", index, replacement.status().message());
  }
  return refused > 0 ? kEvaluatorRefused : 0;
}

}  // namespace chainlab
