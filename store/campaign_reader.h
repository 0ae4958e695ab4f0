// A read-only view of a campaign database for a reader beside a running master (`chainlab
// dashboard`): its own read-only connection (WAL: readers never block the master's commits, nor it
// them), typed rows (store/records.h), and every statement here in store/ with the rest of the
// product's SQL. Each call is one short read transaction, so what it returns is one state the
// campaign passed through. Nothing here ever writes.
//
// It follows a campaign that grows while it is read (`chainlab grow`: a larger budget, more runs per
// trial, more variants, the runs renumbered): every call first re-reads the stored config (one
// row) and the schema version, in the same transaction as the rest, and parses the config again
// when its text changed; what a call returns was read under the layout it carries or names.
//
// Thread-safe: calls are serialised on one connection (each takes milliseconds).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "campaign/campaign_config.h"
#include "campaign/growth.h"
#include "common/status.h"
#include "store/fig4.h"
#include "store/records.h"
#include "store/sqlite_util.h"
#include "store/store.h"

namespace chainlab {

// The campaign as the stored config and schema describe it now.
struct CampaignLayout {
  CampaignConfig config;
  std::string config_toml;  // as stored (the campaign row)
  int schema_version = 0;
  std::int64_t version = 0;  // 0 when opened; one more each time the stored config or schema changed
};

// Sums over every run.
struct RunTotals {
  std::int64_t runs = 0, done = 0;
  std::int64_t evaluations = 0, steps_spent = 0;
  double cpu_seconds_spent = 0;
  std::int64_t successes = 0, easings = 0;
  double best_progress = 0;  // m: the largest target_distance - initial_distance (0 for none)
  double budget_used = 0;    // each run's spend in the budget's unit, counted up to the budget
};

// What a campaign overview is made of, read in one transaction.
struct CampaignSnapshot {
  std::shared_ptr<const CampaignLayout> layout;  // what it was read under
  CampaignRecord campaign;
  std::vector<VariantRecord> variants;  // in variant order
  RunTotals totals;
  std::optional<ProgressPoint> last_progress;    // the newest master_progress row (none before schema 3)
  std::optional<ProgressPoint> window_progress;  // the oldest row at or after last - window, if any
  std::vector<WorkerSeen> workers;               // most recently seen first, at most kMaxWorkerRows
  std::vector<std::pair<std::string, ConfigChange>> changes;  // (at, change): how it was grown (schema 4)
};

// Every variant and every run, read in one transaction: what the variants' comparison is made of.
struct VariantRuns {
  std::shared_ptr<const CampaignLayout> layout;
  std::vector<VariantRecord> variants;  // in variant order
  std::vector<RunRecord> runs;          // in run order
};

// Fig. 4 of each variant's runs (ReadFig4 restricted to the variant; before schema 6, of every run,
// the one variant's), read in one transaction.
struct Fig4ByVariant {
  std::shared_ptr<const CampaignLayout> layout;
  std::vector<VariantRecord> variants;  // in variant order
  std::vector<Fig4> figures;            // one per variant, in variant order
};

// One run with its history.
struct RunDetail {
  RunRecord run;
  std::vector<FitnessPoint> curve;  // in the order the run spent its steps (adoptions first at a tie)
  std::vector<SuccessRecord> successes;
  std::vector<ScaffoldEventRecord> events;
};

class CampaignReader {
 public:
  // At most this many workers rows a snapshot holds.
  static constexpr int kMaxWorkerRows = 200;

  // Opens `path` read-only after the checks `chainlab status` and `chainlab report` make: a missing
  // file, a file that is not SQLite, a database of another application, a newer schema or a
  // database without a campaign is an error naming the file and the problem.
  static Result<std::unique_ptr<CampaignReader>> Open(const std::string& path);

  // The layout as last read (refreshed by every call below, not by this one).
  std::shared_ptr<const CampaignLayout> layout();

  // PRAGMA data_version: changes whenever another connection (the master) has committed.
  Result<std::int64_t> DataVersion();

  // The campaign row, its variants, the runs' totals, the master's progress over the last
  // `window_seconds` before its newest progress row, and the workers seen.
  Result<CampaignSnapshot> Snapshot(double window_seconds);
  // Every run's current state, in run order.
  Result<std::vector<RunRecord>> Runs();
  // Every variant and every run's current state.
  Result<VariantRuns> Variants();
  // One run with its history; nullopt for a run the campaign does not have.
  Result<std::optional<RunDetail>> Run(int run_id);
  // Fig. 4 (store/fig4.h) of each variant's runs, from the views of store/fig4.sql.
  Result<Fig4ByVariant> Fig4Tables();
  // The generation of a run's success `seq` (success) or lineage entry `ordinal` (when it succeeded,
  // or was adopted): what a replay re-evaluates; nullopt if there is none.
  Result<std::optional<std::int64_t>> GenerationOf(int run_id, bool success, std::int64_t number);

 private:
  CampaignReader(Database db, std::shared_ptr<const CampaignLayout> layout)
      : db_(std::move(db)), layout_(std::move(layout)) {}
  // Runs `body` inside one read transaction, serialised with the other calls, after Follow().
  template <typename T, typename Body>
  Result<T> InRead(Body&& body);
  // Re-reads the stored config and schema version; a new layout_ if either changed. Errors: the
  // campaign row or schema_version row missing, a stored config that does not parse.
  Status Follow();
  // The variants rows (inside a read transaction).
  Result<std::vector<VariantRecord>> ReadVariants();
  // Every run (inside a read transaction).
  Result<std::vector<RunRecord>> ReadRuns();

  std::mutex mutex_;
  Database db_;
  std::shared_ptr<const CampaignLayout> layout_;
};

}  // namespace chainlab
