#include "worker/supervisor.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <thread>

#include <spdlog/spdlog.h>

#include "common/duration_text.h"
#include "common/exit_codes.h"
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
    e.give_up_after_ms = o.give_up_after_ms;
    SetLogRole("worker", true);
    return RunEvaluator(e, StopRequested());
  });
}

}  // namespace

int SupervisorExitCode(const std::vector<int>& ended, bool stopped_by_signal) {
  if (stopped_by_signal) return kExitOk;
  for (int code : {kEvaluatorRefused, kEvaluatorFailed, kEvaluatorGaveUp}) {
    if (std::find(ended.begin(), ended.end(), code) != ended.end()) return code;
  }
  return kExitOk;
}

int Supervise(const SupervisorOptions& o) {
  InstallStopSignalHandlers();
  SetLogRole("worker supervisor", true);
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
  unsigned hangups = HangUps();  // SIGHUPs passed on (with a log file: each process reopens its own)
  std::vector<int> ended;  // the exit code of each evaluator that was not restarted
  while (!children.empty()) {
    if (StopRequested().load() && !forwarded) {
      spdlog::info("stopping: each evaluator finishes the evaluation in hand");
      for (const auto& [pid, index] : children) kill(pid, SIGTERM);
      forwarded = true;
    }
    if (HangUps() != hangups) {
      hangups = HangUps();
      for (const auto& [pid, index] : children) kill(pid, SIGHUP);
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
      ended.push_back(code);
      continue;
    }
    if (code == kEvaluatorRefused || code == kEvaluatorFailed || code == kEvaluatorGaveUp) {
      spdlog::error("evaluator {} exited with code {}: not restarting it", index, code);
      ended.push_back(code);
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
  // None left that could be started or restarted: they could not start.
  if (ended.empty() && !StopRequested().load()) ended.push_back(kEvaluatorFailed);
  const int exit_code = SupervisorExitCode(ended, StopRequested().load());
  if (exit_code == kExitWorkerRefused) {
    spdlog::error("the master at {} refused this worker (exit {}): see above", o.endpoint, exit_code);
  } else if (exit_code == kExitWorkerFailed) {
    spdlog::error("evaluators could not start (exit {}): see above", exit_code);
  } else if (exit_code == kExitWorkerGaveUp) {
    spdlog::error("gave up (exit {}): no master answered at {} for {} (--give-up-after)", exit_code, o.endpoint,
                  FormatDuration(static_cast<double>(o.give_up_after_ms) / 1000));
  }
  return exit_code;
}

}  // namespace chainlab
