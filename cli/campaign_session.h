// What `chainlab run` and `chainlab master` share: their flags, and one campaign session (open the
// database, or create it where that was asked for, bind, optionally start local workers, run the
// master's loop, print the summary). Creating a campaign is always an explicit step: `chainlab
// create`, `master --create`, or `run` given --config (and `run` with neither --db nor --config, the
// demo in campaign.db); a missing database is otherwise refused by name, before anything is written.
// `chainlab master` is secure by default (docs/security.md): with --curve-key and
// --allow its traffic is CurveZMQ and only listed workers get in, on any address; without keys it
// binds only loopback (or ipc/inproc) unless --insecure is given. Key or list errors exit 2 before
// any database is touched.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "store/campaign.h"
#include "store/campaign_lock.h"

namespace chainlab {

struct CampaignOptions {
  std::string db = "campaign.db";
  std::optional<std::string> config;
  std::string bind = "tcp://127.0.0.1:5555";
  bool insecure = false;
  int processes = 0;  // local evaluator processes of `run`; 0: one per core
  bool quiet = false;
  bool allow_null = false;
  int prefetch = 2;
  int heartbeat_ms = 1000;
  int worker_timeout_ms = 10000;
  double lease_seconds = 60;  // MasterOptions::lease_base_seconds
  std::string endpoint_file;
  std::string curve_secret;  // FILE.key of the master, or ""
  std::string allow;         // allow-list file or folder, or ""
  std::string speculation;   // "" (the config's), "auto" or 1..64
  std::string verify;        // "" (the config's), "none", "adopted" or "all"
  std::string confirm_machines;  // "" (the config's), "1", "2" or "auto"
  std::string log_file;          // also append the log here (common/logging.h LogToFile), or ""
  std::string log_format = "text";  // every log line as text or json (common/logging.h)
  bool create = false;           // create the campaign from `config` if the database is missing
  std::string metrics;             // --metrics HOST:PORT (cli/metrics_endpoint.h), or "": none
  std::string metrics_token_file;  // the token a non-loopback --metrics requires, or ""
};

// The flags both commands take (--db, --config, -q, --prefetch, --heartbeat-ms,
// --worker-timeout-ms, --lease-seconds, --speculation, --verify, --confirm-machines, --log-file, --log-format, --metrics, --metrics-token-file); --db is required
// when need_db.
void AddCampaignOptions(CLI::App* cmd, CampaignOptions& options, bool need_db);

// The campaign of `db`, opened to be run or created (with `create`, when the file is missing, from
// `config`, which is then required), with this machine's fingerprints; under `lock`, which it takes.
// `*numerics` is set to this machine's numerics fingerprint. Errors name the database or the config.
Result<OpenCampaign> OpenSessionCampaign(const std::string& db, const std::optional<std::string>& config, bool create,
                                         std::unique_ptr<CampaignLock>* lock, std::string* numerics);

// Runs one session of the campaign in options.db. With local_workers, starts `chainlab worker`
// with options.processes evaluators against the bound endpoint (and the same --log-file) and stops
// it at the end. A missing database without options.create is refused (kExitUsage) with the command
// line that creates it (`creating_hint`), before anything is written. Exit status
// (common/exit_codes.h): kExitOk when every run is done, kExitStopped when stopped by a signal,
// kExitFailed when stopped otherwise or when the session failed after it started, kExitUsage or
// kExitDamaged when refused before anything was written.
int RunCampaignSession(const std::string& command, const CampaignOptions& options, bool local_workers,
                       const std::string& creating_hint);

}  // namespace chainlab
