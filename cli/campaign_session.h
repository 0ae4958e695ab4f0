// What `chainlab run` and `chainlab master` share: their flags, and one campaign session (open or
// create the database, bind, optionally start local workers, run the master's loop, print the
// summary). `chainlab master` is secure by default (docs/security.md): with --curve-key and
// --allow its traffic is CurveZMQ and only listed workers get in, on any address; without keys it
// binds only loopback (or ipc/inproc) unless --insecure is given. Key or list errors exit 2 before
// any database is touched.
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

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
};

// The flags both commands take (--db, --config, -q, --prefetch, --heartbeat-ms,
// --worker-timeout-ms, --lease-seconds, --speculation, --verify, --confirm-machines, --log-file); --db is required
// when need_db.
void AddCampaignOptions(CLI::App* cmd, CampaignOptions& options, bool need_db);

// Runs one session of the campaign in options.db. With local_workers, starts `chainlab worker`
// with options.processes evaluators against the bound endpoint (and the same --log-file) and stops
// it at the end. Exit
// status: 0 when every run is done, 130 when stopped by a signal, 1 when stopped otherwise,
// kExitUsage for bad input.
int RunCampaignSession(const std::string& command, const CampaignOptions& options, bool local_workers);

}  // namespace chainlab
