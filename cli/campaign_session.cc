#include "cli/campaign_session.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "cli/curve_options.h"
#include "cli/fail.h"
#include "cli/metrics_endpoint.h"
#include "cli/summary.h"
#include "common/exit_codes.h"
#include "common/host.h"
#include "common/logging.h"
#include "common/net_address.h"
#include "common/self_executable.h"
#include "common/stop_signal.h"
#include "common/subprocess.h"
#include "master/scheduler.h"
#include "store/campaign.h"
#include "store/campaign_lock.h"
#include "worker/model_description.h"
#include "worker/numerics_fingerprint.h"

namespace chainlab {
namespace {

// Written to a temporary name and renamed, so that a reader never sees half an endpoint.
void WriteEndpointFile(const std::string& path, const std::string& endpoint) {
  const std::string partial = path + ".partial";
  if (std::FILE* f = std::fopen(partial.c_str(), "w")) {
    std::fprintf(f, "%s\n", endpoint.c_str());
    std::fclose(f);
    std::rename(partial.c_str(), path.c_str());
  }
}

MasterOptions ToMasterOptions(const CampaignOptions& o) {
  MasterOptions m;
  m.bind = o.bind;
  m.progress = !o.quiet;
  m.allow_null_evaluators = o.allow_null;
  m.prefetch = o.prefetch;
  m.heartbeat_ms = o.heartbeat_ms;
  m.worker_timeout_ms = o.worker_timeout_ms;
  m.lease_base_seconds = o.lease_seconds;
  return m;
}

// --speculation: unset, or a valid setting; an error names the flag.
Result<std::optional<int>> ParseSpeculation(const std::string& text) {
  if (text.empty()) return std::optional<int>();
  if (text == "auto") return std::optional<int>(kSpeculationAuto);
  try {
    std::size_t used = 0;
    const int k = std::stoi(text, &used);
    if (used == text.size() && k >= 1 && k <= kMaxSpeculation) return std::optional<int>(k);
  } catch (const std::exception&) {
  }
  return Status::InvalidArgument("--speculation " + text + ": must be auto or an integer from 1 to " +
                                 std::to_string(kMaxSpeculation));
}

}  // namespace

void AddCampaignOptions(CLI::App* cmd, CampaignOptions& o, bool need_db) {
  auto* db = cmd->add_option("--db", o.db, "The campaign database (SQLite)");
  if (need_db) db->required();
  else db->capture_default_str();
  cmd->add_option("--config", o.config,
                  "demo, trials, variants, paper, or a TOML file (docs/config.md): creates the campaign (`run`, "
                  "`master --create`); on a later start it may be left out, and if given must describe the stored "
                  "campaign (the same value is accepted, another refused)");
  cmd->add_flag("-q,--quiet", o.quiet, "No progress line");
  cmd->add_option("--prefetch", o.prefetch, "Items kept queued at each worker beyond its capacity")
      ->capture_default_str();
  cmd->add_option("--heartbeat-ms", o.heartbeat_ms, "Heartbeat interval")->capture_default_str();
  cmd->add_option("--worker-timeout-ms", o.worker_timeout_ms, "A worker silent this long is gone")
      ->capture_default_str();
  cmd->add_option("--lease-seconds", o.lease_seconds,
                  fmt::format("A connected worker's lease expires after this many seconds plus {:g} s per step "
                              "asked, and the evaluation is given to another worker (docs/cluster.md)",
                              MasterOptions{}.lease_per_step_seconds))
      ->check(CLI::Range(0.1, 86400.0))
      ->capture_default_str();
  cmd->add_option(
      "--speculation", o.speculation,
      "Evaluations in flight per run: auto, or 1 (none) to 64 (default: the config's scheduler.speculation; "
      "docs/speculation.md)");
  cmd->add_option("--verify", o.verify,
                  "Results confirmed by another machine (another address) before they are applied: none, adopted or "
                  "all (default: the config's scheduler.verify; docs/verification.md)");
  cmd->add_option("--confirm-machines", o.confirm_machines,
                  "Machines that must give a result that changes a lineage: 1, 2 or auto (2 once a worker connects "
                  "from another machine; default: the config's scheduler.confirm_machines; docs/verification.md)");
  cmd->add_option("--log-file", o.log_file,
                  "Also append the log (and errors) to this file, reopened on SIGHUP; `run` passes it to its workers "
                  "(docs/logs.md)");
  cmd->add_option("--log-format", o.log_format,
                  "Log lines as text or json (one object a line); `run` passes it to its workers (docs/logs.md)")
      ->capture_default_str();
  cmd->add_option("--metrics", o.metrics,
                  "Serve Prometheus metrics and a health check on HOST:PORT (GET /metrics, /healthz; loopback unless "
                  "--metrics-token-file; docs/metrics.md)");
  cmd->add_option("--metrics-token-file", o.metrics_token_file,
                  "The token every metrics request must carry (Authorization: Bearer); needed off loopback");
}

Result<OpenCampaign> OpenSessionCampaign(const std::string& db, const std::optional<std::string>& config, bool create,
                                         std::unique_ptr<CampaignLock>* lock, std::string* numerics) {
  if (create && !config && access(db.c_str(), F_OK) != 0) {
    return Status::InvalidArgument("no database at '" + db + "' yet: creating it needs --config demo|trials|variants|paper|FILE");
  }
  auto locked = CampaignLock::Acquire(db);
  if (!locked.ok()) return locked.status();
  *lock = std::move(locked).value();
  // This command computes the numerics fingerprint a new campaign records (never a worker).
  auto computed = NumericsFingerprint();
  if (!computed.ok()) return Status::Internal("cannot compute the numerics fingerprint: " + computed.status().message());
  *numerics = computed.value();
  auto opened = OpenOrCreateCampaign(db, config, {ModelFingerprint(), *numerics, {}},
                                     [](const ModelParameters& m) { return ModelFingerprint(m); });
  if (!opened.ok()) return opened.status();
  if (opened.value().fingerprints.numerics.empty()) opened.value().fingerprints.numerics = *numerics;
  return opened;
}

int RunCampaignSession(const std::string& command, const CampaignOptions& o, bool local_workers,
                       const std::string& creating_hint) {
  InstallStopSignalHandlers();
  SetLogRole("master", false);
  auto log_format = ParseLogFormat(o.log_format);
  if (!log_format.ok()) return Fail(command, log_format.status());
  SetLogFormat(log_format.value());
  if (!o.log_file.empty()) {
    if (Status logging = LogToFile(o.log_file); !logging.ok()) return Fail(command, logging.message());
  }
  auto speculation = ParseSpeculation(o.speculation);
  if (!speculation.ok()) return Fail(command, speculation.status().message());
  std::optional<VerifyPolicy> verify;
  if (!o.verify.empty()) {
    auto policy = ParseVerifyPolicy(o.verify);
    if (!policy.ok()) return Fail(command, "--verify: " + policy.status().message());
    verify = policy.value();
  }
  std::optional<int> confirm_machines;
  if (!o.confirm_machines.empty()) {
    auto n = ParseConfirmMachines(o.confirm_machines);
    if (!n.ok()) return Fail(command, "--confirm-machines: " + n.status().message());
    confirm_machines = n.value();
  }
  auto curve = LoadCurveServerKeys(o.curve_secret, o.allow);
  if (!curve.ok()) return Fail(command, curve.status().message());
  if (curve.value() && o.insecure) {
    spdlog::warn("--insecure has no effect: with --curve-key the master authenticates every worker (CurveZMQ)");
  }
  if (!curve.value() && !IsLoopbackEndpoint(o.bind) && !o.insecure) {
    return Fail(command, "binding " + o.bind +
                             " exposes the master to the network without authentication; "
                             "give it keys (--curve-key FILE.key --allow PATH, see docs/security.md) "
                             "or add --insecure to do it anyway");
  }
  // A missing database is a campaign only where creating one was asked for; refused here, before
  // the lock file beside it or anything else is written.
  if (!o.create && access(o.db.c_str(), F_OK) != 0) {
    return Fail(command, "no database at '" + o.db + "': `chainlab " + command +
                             "` creates a campaign only when told to; if this is the right path, create it once with: " +
                             creating_hint);
  }
  // Before the database: a port in use or a bad token is refused with nothing written.
  std::unique_ptr<MetricsEndpoint> metrics;
  if (!o.metrics.empty()) {
    auto started = MetricsEndpoint::Start(o.metrics, o.metrics_token_file, o.db);
    if (!started.ok()) return Fail(command, started.status());
    metrics = std::move(started).value();
  } else if (!o.metrics_token_file.empty()) {
    return Fail(command, "--metrics-token-file needs --metrics HOST:PORT");
  }
  std::unique_ptr<CampaignLock> lock;
  std::string numerics;
  auto opened = OpenSessionCampaign(o.db, o.config, o.create, &lock, &numerics);
  if (!opened.ok()) return Fail(command, opened.status());
  OpenCampaign& campaign = opened.value();
  spdlog::info("{} campaign '{}' in {} ({} runs), numerics {}", campaign.resumed ? "resuming" : "created",
               campaign.config.name, o.db, campaign.runs.size(), campaign.fingerprints.numerics);
  if (campaign.fingerprints.numerics != numerics) {
    const std::string why = "this machine (" + CpuDescription() + ") computes numerics fingerprint " +
                            numerics + ", the campaign was created with " + campaign.fingerprints.numerics;
    // The master's own arithmetic does not depend on it (README, "Determinism"); its workers here would.
    if (local_workers) {
      return Fail(command, why + ": its workers would be refused; resume it with `chainlab master` here and workers "
                                 "that compute " + campaign.fingerprints.numerics + " (chainlab worker --check)");
    }
    spdlog::warn("{}: workers started on this machine will be refused", why);
  }

  pid_t workers = -1;
  auto on_bound = [&](const std::string& endpoint) {
    if (!o.endpoint_file.empty()) WriteEndpointFile(o.endpoint_file, endpoint);
    if (!local_workers) return;
    const std::string processes = std::to_string(o.processes > 0 ? o.processes : DefaultProcessCount());
    std::vector<std::string> argv = {"chainlab", "worker", "--connect", endpoint, "-j", processes,
                                     "--log-format", o.log_format};
    if (!o.log_file.empty()) argv.insert(argv.end(), {"--log-file", o.log_file});
    auto pid = SpawnProgram(SelfExecutable(), argv);
    if (pid.ok()) workers = pid.value();
    else spdlog::error("cannot start the local workers: {}", pid.status().message());
    if (workers > 0) ForwardHangUpTo(workers);  // with a log file, they reopen theirs too
  };
  MasterOptions options = ToMasterOptions(o);
  options.curve = std::move(curve.value());
  options.speculation = speculation.value();
  options.verify = verify;
  options.confirm_machines = confirm_machines;
  options.metrics = metrics.get();
  auto summary = RunMaster(campaign.config, campaign.fingerprints, *campaign.store, std::move(campaign.runs), options,
                           StopRequested(), on_bound);
  if (workers > 0) {
    // Its evaluators follow the supervisor; they finish the evaluation in hand first.
    ForwardHangUpTo(0);
    auto end = StopChild(workers);
    if (end && end->killed) spdlog::warn("local workers (pid {}) did not stop within 15 s: killed them", workers);
  }
  // Whatever failed now failed after the session started (a bind, a commit): kExitFailed.
  if (!summary.ok()) return FailRunning(command, summary.status().message());
  if (local_workers || summary.value().complete) {
    auto text = FormatSummary(*campaign.store);
    if (text.ok()) std::cout << text.value();
  }
  return summary.value().complete ? kExitOk : (StopRequested().load() ? kExitStopped : kExitFailed);
}

}  // namespace chainlab
