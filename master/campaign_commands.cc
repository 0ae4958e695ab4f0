#include "master/campaign_commands.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "common/stop_signal.h"
#include "master/campaign.h"
#include "master/scheduler.h"
#include "master/summary.h"
#include "proto/curve_keys.h"
#include "worker/model_description.h"

namespace chainlab {
namespace {


int Fail(const std::string& command, const std::string& message) {
  std::cerr << "chainlab " << command << ": error: " << message << "\n";
  return 2;
}

// Without CURVE keys, binding anything but loopback is refused unless the user says --insecure.
bool IsLoopback(const std::string& endpoint) {
  return endpoint.rfind("tcp://127.", 0) == 0 || endpoint.rfind("tcp://localhost:", 0) == 0 ||
         endpoint.rfind("tcp://[::1]:", 0) == 0 || endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0;
}

// Stops the local worker supervisor: SIGTERM (repeated each second: one sent while the child was
// still between fork and exec is lost), then SIGKILL after 15 s. Its evaluators follow it.
void StopLocalWorkers(pid_t supervisor) {
  for (int tick = 0; tick < 150; ++tick) {
    if (tick % 10 == 0) kill(supervisor, SIGTERM);
    int status = 0;
    if (waitpid(supervisor, &status, WNOHANG) == supervisor) return;
    usleep(100000);
  }
  spdlog::warn("local workers (pid {}) did not stop within 15 s: killing them", supervisor);
  kill(supervisor, SIGKILL);
  int status = 0;
  waitpid(supervisor, &status, 0);
}

struct CampaignOptions {
  std::string db = "campaign.db";
  std::optional<std::string> config;
  std::string bind = "tcp://127.0.0.1:5555";
  bool insecure = false;
  int processes = 0;
  bool quiet = false;
  bool allow_null = false;
  int prefetch = 2;
  int heartbeat_ms = 1000;
  int worker_timeout_ms = 10000;
  std::string endpoint_file;
  std::string curve_secret;  // FILE.key of the master, or ""
  std::string allow;         // allow-list file or folder, or ""
};

// The master's CURVE keys from --curve-secret and --allow: nullopt if neither is given; an error
// if only one is, if libzmq lacks CURVE, or if a file is unreadable or malformed.
Result<std::optional<CurveServerKeys>> LoadCurveServerKeys(const CampaignOptions& o) {
  if (o.curve_secret.empty() && o.allow.empty()) return std::optional<CurveServerKeys>();
  if (o.curve_secret.empty() || o.allow.empty()) {
    return Status::InvalidArgument(std::string(o.allow.empty() ? "--curve-secret needs --allow" : "--allow needs --curve-secret") +
                                   " (the master's key pair and the allow-list of worker public keys go together)");
  }
  if (!CurveAvailable()) {
    return Status::FailedPrecondition("this libzmq was built without CURVE support (zmq_has(\"curve\") is false): "
                                      "--curve-secret cannot work");
  }
  auto pair = ReadKeyPairFile(o.curve_secret);
  if (!pair.ok()) return Status::InvalidArgument("--curve-secret: " + pair.status().message());
  if (std::string problem = KeyFilePermissionProblem(o.curve_secret); !problem.empty()) spdlog::warn("{}", problem);
  auto allowed = ReadAllowList(o.allow);
  if (!allowed.ok()) return Status::InvalidArgument("--allow: " + allowed.status().message());
  spdlog::info("CURVE: master public key {}; {} worker key(s) allowed from {}", pair.value().public_z85,
               allowed.value().size(), o.allow);
  return std::optional<CurveServerKeys>(CurveServerKeys{pair.value().secret_z85, std::move(allowed.value())});
}

MasterOptions ToMasterOptions(const CampaignOptions& o) {
  MasterOptions m;
  m.bind = o.bind;
  m.progress = !o.quiet;
  m.allow_null_evaluators = o.allow_null;
  m.prefetch = o.prefetch;
  m.heartbeat_ms = o.heartbeat_ms;
  m.worker_timeout_ms = o.worker_timeout_ms;
  return m;
}

int RunMasterCommand(const std::string& command, const CampaignOptions& o, bool local_workers) {
  InstallStopSignalHandlers();
  auto curve = LoadCurveServerKeys(o);
  if (!curve.ok()) return Fail(command, curve.status().message());
  if (curve.value() && o.insecure) {
    spdlog::warn("--insecure has no effect: with --curve-secret the master authenticates every worker (CurveZMQ)");
  }
  if (!curve.value() && !IsLoopback(o.bind) && !o.insecure) {
    return Fail(command, "binding " + o.bind + " exposes the master to the network without authentication; "
                         "give it keys (--curve-secret FILE.key --allow PATH, see docs/security.md) "
                         "or add --insecure to do it anyway");
  }
  const std::string fingerprint = ModelFingerprint();
  auto opened = OpenOrCreateCampaign(o.db, o.config, fingerprint);
  if (!opened.ok()) return Fail(command, opened.status().message());
  OpenCampaign& campaign = opened.value();
  spdlog::info("{} campaign '{}' in {} ({} runs)", campaign.resumed ? "resuming" : "created", campaign.config.name, o.db,
               campaign.runs.size());

  pid_t workers = -1;
  auto start_workers = [&](const std::string& endpoint) {
    if (!o.endpoint_file.empty()) {
      // Written to a temporary name and renamed, so that a reader never sees half an endpoint.
      const std::string partial = o.endpoint_file + ".partial";
      if (std::FILE* f = std::fopen(partial.c_str(), "w")) {
        std::fprintf(f, "%s\n", endpoint.c_str());
        std::fclose(f);
        std::rename(partial.c_str(), o.endpoint_file.c_str());
      }
    }
    if (!local_workers) return;
    const pid_t master_pid = getpid();
    workers = fork();
    if (workers == 0) {
      // Local workers end with their master, even one killed with SIGKILL.
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != master_pid) _exit(0);  // the master died before prctl took effect
      const std::string processes = std::to_string(o.processes > 0 ? o.processes : std::max(1u, std::thread::hardware_concurrency()));
      execl("/proc/self/exe", "chainlab", "worker", "--connect", endpoint.c_str(), "-j", processes.c_str(),
            static_cast<char*>(nullptr));
      _exit(127);
    }
  };
  MasterOptions options = ToMasterOptions(o);
  options.curve = std::move(curve.value());
  auto summary = RunMaster(campaign.config, fingerprint, *campaign.store, std::move(campaign.runs), options,
                           StopRequested(), start_workers);
  if (workers > 0) StopLocalWorkers(workers);
  if (!summary.ok()) return Fail(command, summary.status().message());
  if (local_workers || summary.value().complete) {
    auto text = FormatSummary(*campaign.store);
    if (text.ok()) std::cout << text.value();
  }
  return summary.value().complete ? 0 : (StopRequested().load() ? 130 : 1);
}

void AddCampaignOptions(CLI::App* cmd, CampaignOptions& o, bool need_db) {
  auto* db = cmd->add_option("--db", o.db, "The campaign database (SQLite)");
  if (need_db) db->required();
  else db->capture_default_str();
  cmd->add_option("--config", o.config, "demo, paper, or a TOML file (docs/config.md); only to create");
  cmd->add_flag("-q,--quiet", o.quiet, "No progress line");
  cmd->add_option("--prefetch", o.prefetch, "Items kept queued at each worker beyond its capacity")->capture_default_str();
  cmd->add_option("--heartbeat-ms", o.heartbeat_ms, "Heartbeat interval")->capture_default_str();
  cmd->add_option("--worker-timeout-ms", o.worker_timeout_ms, "A worker silent this long is gone")->capture_default_str();
}

}  // namespace

void AddMasterCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* cmd = app.add_subcommand("master", "Run a campaign's master: create it, or resume it from its database");
  AddCampaignOptions(cmd, *o, true);
  cmd->add_option("--bind", o->bind, "Endpoint to listen on, e.g. tcp://*:5555")->capture_default_str();
  cmd->add_flag("--insecure", o->insecure, "Allow binding a non-loopback address without authentication");
  cmd->add_option("--curve-secret", o->curve_secret, "The master's key pair (FILE.key from chainlab keygen); needs --allow");
  cmd->add_option("--allow", o->allow, "Worker public keys let in: a folder of *.pub files or a file of keys, one a line");
  cmd->add_flag("--allow-null", o->allow_null, "Accept null evaluators (benchmarks)");
  cmd->add_option("--endpoint-file", o->endpoint_file, "Write the bound endpoint to this file (with --bind ...:*)");
  cmd->callback([o, exit_code] { *exit_code = RunMasterCommand("master", *o, false); });
}

void AddRunCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Run a campaign on this machine: master and local workers");
  AddCampaignOptions(cmd, *o, false);
  cmd->add_option("-j,--processes", o->processes, "Local evaluator processes (default: one per core)");
  cmd->callback([o, exit_code] {
    o->bind = "tcp://127.0.0.1:*";
    if (!o->config) {
      if (access(o->db.c_str(), F_OK) != 0) o->config = "demo";  // a new database: the demo campaign
    }
    *exit_code = RunMasterCommand("run", *o, true);
  });
}

void AddStatusCommand(CLI::App& app, int* exit_code) {
  auto db = std::make_shared<std::string>();
  auto hash = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("status", "Print the summary of a campaign database");
  cmd->add_option("--db", *db, "The campaign database")->required();
  cmd->add_flag("--lineage-hash", *hash, "Print only the hash of the lineage, scaffold and success tables");
  cmd->callback([db, hash, exit_code] {
    auto campaign = OpenExistingCampaign(*db);
    if (!campaign.ok()) {
      *exit_code = Fail("status", campaign.status().message());
      return;
    }
    Store& store = *campaign.value().store;
    auto text = *hash ? store.LineageHash() : FormatSummary(store);
    if (!text.ok()) {
      *exit_code = Fail("status", text.status().message());
      return;
    }
    std::cout << text.value() << (*hash ? "\n" : "");
    *exit_code = 0;
  });
}

}  // namespace chainlab
