// `chainlab status --db FILE [--lineage-hash | --run-hashes | --json | --watch [SECONDS]]`: the
// summary of any campaign database, running or not, opened read-only: the per-trial table, then the
// progress (cli/campaign_progress.h: budget spent, rate over the last minute, ETA, the master's last
// progress record, the workers connected per host). --lineage-hash prints only the determinism hash
// (store/lineage_hash.h); --run-hashes one line per run: its place, variant and its own lineage hash
// (without its run id, so that the same run of two campaigns numbered differently compares equal);
// --json one JSON object (cli/status_json.h); --watch prints the summary again every SECONDS
// (default 2, 1..3600) until SIGINT or SIGTERM, or --watch-count refreshes; --watch --json prints
// the JSON object of each refresh as one line (JSON lines: no screen clearing, no header line).
// Every kind first runs SQLite's quick_check on the file (store/integrity.h; --watch once, at its
// first refresh; --no-check: never): a damaged database is named at the top ("DAMAGED: ...", and
// `integrity` in --json; exit 1 after the status, --watch too), and its hashes are refused. The summary ends
// with whether this chainlab can resume the database (cli/status_checks.h; `resume` in --json).
#include <chrono>
#include <iostream>
#include <memory>
#include <thread>

#include <unistd.h>

#include "cli/campaign_progress.h"
#include "cli/commands.h"
#include "cli/fail.h"
#include "cli/status_checks.h"
#include "cli/status_json.h"
#include "cli/summary.h"
#include "common/clock.h"
#include "common/duration_text.h"
#include "common/stop_signal.h"
#include "common/version.h"
#include "store/campaign.h"
#include "store/campaign_reader.h"
#include "store/integrity.h"
#include "store/progress_rate.h"
#include "worker/model_description.h"
#include "worker/numerics_fingerprint.h"

namespace chainlab {
namespace {


// "regime R trial T variant NAME index I HASH" per run, in run order.
Result<std::string> RunHashes(const OpenCampaign& campaign) {
  std::string out;
  for (const RunState& run : campaign.runs) {
    auto hash = campaign.store->RunLineageHash(run.run_id);
    if (!hash.ok()) return hash.status();
    out += "regime " + std::to_string(run.regime) + " trial " + std::to_string(run.trial) + " variant " +
           VariantName(campaign.config, run.variant) + " index " + std::to_string(run.index) + " " + hash.value() +
           "\n";
  }
  return out;
}

// The summary table and the progress lines, read now.
Result<std::string> HumanStatus(Store& store, const std::string& db) {
  auto table = FormatSummary(store);
  if (!table.ok()) return table.status();
  auto reader = CampaignReader::Open(db);
  if (!reader.ok()) return reader.status();
  auto snapshot = reader.value()->Snapshot(kRateWindowSeconds);
  if (!snapshot.ok()) return snapshot.status();
  const double now = UnixSeconds();
  return table.value() + FormatProgressLines(ProgressOf(snapshot.value(), now), now);
}

struct StatusOptions {
  std::string db;
  bool hash = false, run_hashes = false, json = false;
  bool no_check = false;      // --no-check: no quick_check
  std::vector<double> watch;  // given: watch; its one value, if any: the interval
  int watch_count = 0;        // 0: until a signal
};

constexpr double kDefaultWatchSeconds = 2.0;

// This machine's numerics fingerprint, computed once per process ("" if it cannot be).
const std::string& ThisMachineNumerics() {
  static const std::string numerics = [] {
    auto n = NumericsFingerprint();
    return n.ok() ? n.value() : std::string();
  }();
  return numerics;
}

// Whether this chainlab can resume `campaign` (CheckResumable, the decision `run` and `master` take).
void CheckResume(const OpenCampaign& campaign, const std::string& db, StatusChecks& checks) {
  auto record = campaign.store->ReadCampaign();
  if (!record.ok()) return;
  checks.made_by_version = record.value().chainlab_version;
  checks.made_with_model = record.value().model_fingerprint;
  checks.campaign_numerics = record.value().numerics_fingerprint;
  checks.chainlab_version = kChainlabVersion;
  checks.model = ModelFingerprint();
  checks.schema_version = campaign.store->schema_version();
  checks.numerics = ThisMachineNumerics();
  checks.resume = CheckResumable(record.value(), campaign.fingerprints.variants, checks.model,
                                 [](const ModelParameters& m) { return ModelFingerprint(m); }, db);
}

struct StatusOutput {
  std::string text;
  bool damaged = false;  // quick_check found damage (the text says so)
};

// One status of the options' kind: the text to print, or the error. `integrity`: quick_check's
// report, computed here when unset (and kept: --watch checks once) unless --no-check.
Result<StatusOutput> StatusText(const StatusOptions& o, std::optional<IntegrityReport>& integrity) {
  StatusChecks checks;
  checks.path = o.db;
  if (!o.no_check && !integrity) {
    auto report = QuickCheckFile(o.db);  // (no file, not a database: OpenExistingCampaign says so)
    if (report.ok()) integrity = report.value();
  }
  checks.integrity = integrity;
  const bool damaged = integrity && !integrity->intact;
  // A damaged database whose status cannot be read (all of it, or the JSON object): the damage, and
  // what failed.
  auto damaged_and = [&](const Status& failed) -> Result<StatusOutput> {
    if (!damaged) return failed;
    if (!o.json || o.hash || o.run_hashes) {
      return Status::DataLoss(DamagedDatabase(o.db, *integrity).message() +
                                        "; the status cannot be read: " + failed.message());
    }
    nlohmann::json out = StatusChecksJson(checks);
    out["error"] = failed.message();
    return StatusOutput{out.dump() + "\n", true};
  };
  auto campaign = OpenExistingCampaign(o.db);
  if (!campaign.ok()) return damaged_and(campaign.status());
  // A hash of a damaged lineage names nothing: the damage instead.
  if (damaged && (o.hash || o.run_hashes)) return DamagedDatabase(o.db, *integrity);
  Store& store = *campaign.value().store;
  if (o.run_hashes) {
    auto hashes = RunHashes(campaign.value());
    if (!hashes.ok()) return hashes.status();
    return StatusOutput{hashes.value()};
  }
  if (o.hash) {
    auto hash = store.LineageHash();
    if (!hash.ok()) return hash.status();
    return StatusOutput{hash.value() + "\n"};
  }
  CheckResume(campaign.value(), o.db, checks);
  if (o.json) {
    auto reader = CampaignReader::Open(o.db);
    if (!reader.ok()) return damaged_and(reader.status());
    auto json = StatusJson(store, *reader.value(), UnixSeconds());
    if (!json.ok()) return damaged_and(json.status());
    json.value().update(StatusChecksJson(checks));
    return StatusOutput{json.value().dump() + "\n", damaged};
  }
  auto text = HumanStatus(store, o.db);
  if (!text.ok()) {
    if (!damaged) return text.status();
    return StatusOutput{FormatIntegrityLine(checks) + "(the rest cannot be read: " + text.status().message() + ")\n",
                        true};
  }
  return StatusOutput{FormatIntegrityLine(checks) + text.value() + FormatResumeLines(checks), damaged};
}

// Prints the human status every `seconds` until a stop signal or `count` refreshes; the exit code:
// kExitDamaged when the file is damaged (as a single status), else 0.
int Watch(const StatusOptions& o, double seconds) {
  const std::atomic<bool>& stop = InstallStopSignalHandlers();
  std::optional<IntegrityReport> integrity;  // checked once, at the first refresh
  bool damaged = false;
  for (int shown = 0; !stop.load() && (o.watch_count == 0 || shown < o.watch_count); ++shown) {
    if (shown > 0) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
      while (!stop.load() && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      if (stop.load()) break;
    }
    auto text = StatusText(o, integrity);
    if (!text.ok()) return Fail("status", text.status());
    if (o.json) {
      // JSON lines: each refresh's object is one line (StatusText's dump ends it), for a reader that
      // parses line by line; its `now` says when.
      std::cout << text.value().text << std::flush;
    } else {
      // On a terminal, clear it first; then the whole status at once.
      std::cout << (isatty(STDOUT_FILENO) ? "\033[H\033[2J" : "") << "chainlab status --watch: every "
                << FormatDuration(seconds) << ", " << LocalTime(UnixSeconds(), "%Y-%m-%d %H:%M:%S")
                << " (Ctrl-C to stop)\n"
                << text.value().text << std::flush;
    }
    damaged = text.value().damaged;
  }
  return damaged ? kExitDamaged : 0;
}

}  // namespace

void AddStatusCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<StatusOptions>();
  CLI::App* cmd = app.add_subcommand("status", "Print the summary of a campaign database");
  cmd->add_option("--db", o->db, "The campaign database")->required();
  auto* hash = cmd->add_flag("--lineage-hash", o->hash, "Print only the hash of the lineage, scaffold and success tables");
  auto* runs = cmd->add_flag("--run-hashes", o->run_hashes,
                             "Print each run's place (regime, trial, variant, index) and the hash of its own lineage");
  auto* json = cmd->add_flag("--json", o->json,
                             "Print one JSON object (for scripts): progress, workers, verification; with --watch, one "
                             "object a line at each refresh (JSON lines)");
  auto* watch = cmd->add_option("--watch", o->watch,
                                "Print the summary again every SECONDS (default 2, 1 to 3600) until interrupted; with "
                                "--json as JSON lines")
                    ->expected(0, 1)
                    ->check(CLI::Range(1.0, 3600.0));
  cmd->add_option("--watch-count", o->watch_count, "With --watch: stop after this many refreshes")
      ->check(CLI::PositiveNumber)
      ->needs(watch);
  cmd->add_flag("--no-check", o->no_check,
                "Do not run SQLite's quick_check first (a read of the whole file, ~1 CPU s per GB; docs/cluster.md, 5a)");
  watch->excludes(hash)->excludes(runs);
  json->excludes(hash)->excludes(runs);
  cmd->callback([o, watch, exit_code] {
    if (watch->count() > 0) {
      // (a bare --watch leaves CLI11's empty value, 0, which the range check does not see)
      *exit_code = Watch(*o, o->watch.empty() || o->watch.front() < 1 ? kDefaultWatchSeconds : o->watch.front());
      return;
    }
    std::optional<IntegrityReport> integrity;
    auto text = StatusText(*o, integrity);
    if (!text.ok()) {
      *exit_code = Fail("status", text.status());
      return;
    }
    std::cout << text.value().text;
    *exit_code = text.value().damaged ? kExitDamaged : 0;
  });
}

}  // namespace chainlab
