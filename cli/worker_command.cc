// `chainlab worker --connect tcp://HOST:PORT [-j N] [--null] [--curve-key FILE.key --server-public
// MASTER.pub] [--log-file FILE]`: N evaluator processes (default: one per core) under a supervisor
// (worker/supervisor.h). With keys (both or neither; read once here, inherited by the evaluators)
// the connection is CurveZMQ and the master is authenticated by its public key; a key error exits 2
// at once, and a master that refuses the key ends every evaluator with exit 3 (kEvaluatorRefused).
// --give-up-after D: the worker exits 5 once no master answered for D. Exit codes: common/exit_codes.h.
#include <algorithm>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/curve_options.h"
#include "cli/fail.h"
#include "cli/version_text.h"
#include "common/duration_text.h"
#include "common/exit_codes.h"
#include "common/host.h"
#include "common/logging.h"
#include "proto/wire.h"
#include "worker/numerics_fingerprint.h"
#include "worker/supervisor.h"

namespace chainlab {
namespace {

// `chainlab worker --check [--expect HEX]`: 0 if the fingerprint could be computed (and equals HEX).
int CheckNumerics(const std::string& expect) {
  const auto numerics = NumericsFingerprint();
  std::cout << VersionText(numerics);
  if (expect.empty()) return 0;
  if (!numerics.ok()) return Fail("worker", numerics.status().message());
  if (numerics.value() == expect) {
    std::cout << "numerics fingerprint " << expect << " as expected: this machine may join the campaign\n";
    return 0;
  }
  std::cout << "numerics fingerprint " << numerics.value() << " differs from the expected " << expect
            << ": a campaign created with " << expect << " refuses this machine's workers (README, \"Determinism\")\n";
  return kExitFailed;
}

}  // namespace

void AddWorkerCommand(CLI::App& app, int* exit_code) {
  struct Options {
    SupervisorOptions supervisor;
    std::string curve_key;      // this worker's FILE.key, or ""
    std::string server_public;  // the master's .pub, or ""
    bool check = false;         // print the fingerprints and exit
    std::string expect;         // with --check: the numerics fingerprint expected
    std::string log_file;       // also append the log here, or ""
    std::string give_up_after;  // a duration (common/duration_text.h), or "": never
    std::string log_format = "text";
  };
  auto o = std::make_shared<Options>();
  o->supervisor.processes = 0;
  CLI::App* cmd = app.add_subcommand("worker", "Evaluate genomes for a master");
  cmd->add_option("--connect", o->supervisor.endpoint, "The master's endpoint, tcp://HOST:PORT");
  cmd->add_flag("--check", o->check,
                "Print this machine's numerics fingerprint (and the version, model fingerprint, CPU) and exit: "
                "a campaign admits workers whose numerics fingerprint equals the one `chainlab status` shows");
  cmd->add_option("--expect", o->expect, "With --check: exit 1 unless the numerics fingerprint is this one");
  cmd->add_option("-j,--processes", o->supervisor.processes, "Evaluator processes (default: one per core)");
  cmd->add_flag("--null", o->supervisor.null_evaluator, "Answer instantly with synthetic results (benchmarks only)");
  cmd->add_option("--null-capacity", o->supervisor.null_capacity,
                  "Slots each null evaluator announces, 1 to " + std::to_string(kMaxHelloCapacity) +
                      " (benchmarks: one process stands in for many cores)")
      ->check(CLI::Range(1, static_cast<int>(kMaxHelloCapacity)))
      ->capture_default_str();
  cmd->add_option("--heartbeat-ms", o->supervisor.heartbeat_ms, "Heartbeat interval")->capture_default_str();
  cmd->add_option("--master-timeout-ms", o->supervisor.master_timeout_ms,
                  "Reconnect after the master is silent this long")
      ->capture_default_str();
  cmd->add_option("--curve-key", o->curve_key,
                  "This worker's key pair (FILE.key from chainlab keygen); needs --server-public");
  cmd->add_option("--server-public", o->server_public, "The master's public key file (MASTER.pub); needs --curve-key");
  cmd->add_flag("--exit-when-complete", o->supervisor.exit_when_complete,
                "Exit (status 0) when the master says the campaign is complete, instead of waiting for it to "
                "come back (a workers-only batch job: deploy/slurm/chainlab-workers.sbatch)");
  cmd->add_option("--give-up-after", o->give_up_after,
                  "Exit (status 5) when no master answered for this long, e.g. 30m: from the start, or since the "
                  "last word of a master (a workers-only batch job: deploy/slurm/chainlab-workers.sbatch)");
  cmd->add_option("--log-file", o->log_file,
                  "Also append the log of the supervisor and its evaluators (and errors) to this file, reopened on "
                  "SIGHUP (docs/logs.md)");
  cmd->add_option("--log-format", o->log_format, "Log lines as text or json (one object a line; docs/logs.md)")
      ->capture_default_str();
  cmd->callback([o, exit_code] {
    auto log_format = ParseLogFormat(o->log_format);
    if (!log_format.ok()) {
      *exit_code = Fail("worker", log_format.status());
      return;
    }
    SetLogFormat(log_format.value());
    if (!o->log_file.empty()) {
      if (Status logging = LogToFile(o->log_file); !logging.ok()) {
        *exit_code = Fail("worker", logging.message());
        return;
      }
    }
    if (o->check) {
      *exit_code = CheckNumerics(o->expect);
      return;
    }
    if (o->supervisor.endpoint.empty()) {
      *exit_code = Fail("worker", "--connect tcp://HOST:PORT is required (or --check)");
      return;
    }
    if (!o->give_up_after.empty()) {
      auto give_up = ParseDuration(o->give_up_after);
      if (!give_up.ok()) {
        *exit_code = Fail("worker", "--give-up-after: " + give_up.status().message());
        return;
      }
      o->supervisor.give_up_after_ms = std::max(1L, static_cast<long>(give_up.value() * 1000));
    }
    auto curve = LoadCurveClientKeys(o->curve_key, o->server_public);
    if (!curve.ok()) {
      *exit_code = Fail("worker", curve.status().message());
      return;
    }
    o->supervisor.curve = std::move(curve.value());
    if (o->supervisor.processes <= 0) o->supervisor.processes = DefaultProcessCount();
    *exit_code = Supervise(o->supervisor);
  });
}

}  // namespace chainlab
