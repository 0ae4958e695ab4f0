#include "worker/worker_command.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <map>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "common/stop_signal.h"
#include "proto/curve_keys.h"
#include "worker/evaluator_peer.h"

namespace chainlab {
namespace {


struct WorkerOptions {
  std::string endpoint;
  int processes = 0;
  bool null_evaluator = false;
  int heartbeat_ms = 1000;
  int master_timeout_ms = 10000;
  std::string curve_key;      // this worker's FILE.key, or ""
  std::string server_public;  // the master's .pub, or ""
  std::optional<CurveClientKeys> curve;  // read from the two files above, once, by the supervisor
};

// The worker's CURVE keys from --curve-key and --server-public: nullopt if neither is given; an
// error if only one is, if libzmq lacks CURVE, or if a file is unreadable or malformed.
Result<std::optional<CurveClientKeys>> LoadCurveClientKeys(const WorkerOptions& o) {
  if (o.curve_key.empty() && o.server_public.empty()) return std::optional<CurveClientKeys>();
  if (o.curve_key.empty() || o.server_public.empty()) {
    return Status::InvalidArgument(std::string(o.curve_key.empty() ? "--server-public needs --curve-key" : "--curve-key needs --server-public") +
                                   " (this worker's key pair and the master's public key go together)");
  }
  if (!CurveAvailable()) {
    return Status::FailedPrecondition("this libzmq was built without CURVE support (zmq_has(\"curve\") is false): "
                                      "--curve-key cannot work");
  }
  auto pair = ReadKeyPairFile(o.curve_key);
  if (!pair.ok()) return Status::InvalidArgument("--curve-key: " + pair.status().message());
  if (std::string problem = KeyFilePermissionProblem(o.curve_key); !problem.empty()) spdlog::warn("{}", problem);
  auto server = ReadPublicKeyFile(o.server_public);
  if (!server.ok()) return Status::InvalidArgument("--server-public: " + server.status().message());
  return std::optional<CurveClientKeys>(CurveClientKeys{pair.value().public_z85, pair.value().secret_z85, server.value()});
}

pid_t StartEvaluator(const WorkerOptions& o, int index) {
  const pid_t supervisor = getpid();
  const pid_t pid = fork();
  if (pid != 0) return pid;  // parent (or -1)
  // Child: a fresh process with no ZeroMQ state inherited (the supervisor never creates any).
  // It ends with its supervisor, even one killed with SIGKILL.
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != supervisor) _exit(0);  // the supervisor died before prctl took effect
  InstallStopSignalHandlers();
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  EvaluatorOptions e;
  e.endpoint = o.endpoint;
  e.worker_id = std::string(host) + ":" + std::to_string(getpid()) + "/" + std::to_string(index);
  e.null_evaluator = o.null_evaluator;
  e.heartbeat_ms = o.heartbeat_ms;
  e.master_timeout_ms = o.master_timeout_ms;
  e.curve = o.curve;
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [worker " + std::to_string(getpid()) + "] [%l] %v");
  _exit(RunEvaluator(e, StopRequested()));
}

int Supervise(const WorkerOptions& o) {
  InstallStopSignalHandlers();
  std::map<pid_t, int> children;  // pid -> evaluator index
  std::map<int, int> restarts;    // index -> consecutive quick deaths
  for (int i = 0; i < o.processes; ++i) {
    const pid_t pid = StartEvaluator(o, i);
    if (pid < 0) {
      spdlog::error("cannot start evaluator process {}", i);
      continue;
    }
    children[pid] = i;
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
    if (code == kEvaluatorRefused || code == kEvaluatorFailed) {
      spdlog::error("evaluator {} exited with code {}: not restarting it", index, code);
      if (code == kEvaluatorRefused) ++refused;
      continue;
    }
    const int delay_ms = std::min(100 << std::min(restarts[index]++, 6), 10000);
    spdlog::warn("evaluator {} (pid {}) died ({}); restarting in {} ms", index, pid,
                 WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) : "exit " + std::to_string(code),
                 delay_ms);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    const pid_t replacement = StartEvaluator(o, index);
    if (replacement > 0) children[replacement] = index;
  }
  return refused > 0 ? kEvaluatorRefused : 0;
}

}  // namespace

void AddWorkerCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<WorkerOptions>();
  CLI::App* cmd = app.add_subcommand("worker", "Evaluate genomes for a master");
  cmd->add_option("--connect", o->endpoint, "The master's endpoint, tcp://HOST:PORT")->required();
  cmd->add_option("-j,--processes", o->processes, "Evaluator processes (default: one per core)");
  cmd->add_flag("--null", o->null_evaluator, "Answer instantly with synthetic results (benchmarks only)");
  cmd->add_option("--heartbeat-ms", o->heartbeat_ms, "Heartbeat interval")->capture_default_str();
  cmd->add_option("--master-timeout-ms", o->master_timeout_ms, "Reconnect after the master is silent this long")
      ->capture_default_str();
  cmd->add_option("--curve-key", o->curve_key, "This worker's key pair (FILE.key from chainlab keygen); needs --server-public");
  cmd->add_option("--server-public", o->server_public, "The master's public key file (MASTER.pub); needs --curve-key");
  cmd->callback([o, exit_code] {
    auto curve = LoadCurveClientKeys(*o);
    if (!curve.ok()) {
      std::cerr << "chainlab worker: error: " << curve.status().message() << "\n";
      *exit_code = 2;
      return;
    }
    o->curve = std::move(curve.value());
    if (o->processes <= 0) o->processes = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [worker supervisor " + std::to_string(getpid()) + "] [%l] %v");
    *exit_code = Supervise(*o);
  });
}

}  // namespace chainlab
