// The campaign database: one SQLite file (WAL) holding the campaign, its runs' state, every parent
// each run adopted (the lineage), scaffold events, successes and the workers seen. This is the
// master's side of store/, the folder that holds every SQL statement of chainlab's C++: the DDL and
// migrations in schema.h, the writes in store.cc, the reads of `status` and `replay` in
// store_queries.cc and store_workers.cc, the determinism hash in lineage_hash.cc, the dashboard's
// read-only view in campaign_reader.h and Fig. 4's views in fig4.sql. The tables' row types are in
// records.h; docs/schema.md documents every table and column.
//
// Writes are buffered and committed together in one transaction (Commit), so the database always
// holds a state the master actually passed through: killing the master loses only the uncommitted
// results, which it recomputes, deterministically, on resume.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "campaign/campaign_config.h"
#include "campaign/growth.h"
#include "campaign/hill_climber.h"
#include "common/result_rules.h"
#include "common/status.h"
#include "store/records.h"
#include "store/schema.h"
#include "store/sqlite_util.h"

namespace chainlab {

// What a campaign is checked against: the robot model and rules its workers must simulate
// (worker/model_description.h) and the bits they must compute them to (worker/numerics_fingerprint.h).
struct CampaignFingerprints {
  std::string model;     // the build's (its default open choices'): what a worker's Hello must name
  std::string numerics;
  // Each variant's model fingerprint (worker/model_description.h ModelFingerprint of its open
  // choices), in variant order; a campaign without variants has one, equal to `model`.
  std::vector<std::string> variants;
};

// A model's fingerprint from its open choices (worker/model_description.h ModelFingerprint): the
// store does not simulate, so whoever opens a campaign passes it in.
using ModelFingerprinter = std::function<std::string(const ModelParameters&)>;

// Each variant's model fingerprint: `fingerprint_of` its open choices (VariantConfig), or for a
// campaign without variants and no `fingerprint_of`, `model`. An error if the campaign has variants
// and no `fingerprint_of` is given.
Result<std::vector<std::string>> VariantFingerprints(const CampaignConfig& config, const std::string& model,
                                                     const ModelFingerprinter& fingerprint_of);

// The campaign row of `db` (a connection of the store or of a reader). NotFound, naming the file,
// if there is none.
Result<CampaignRecord> ReadCampaignRecord(Database& db);

// Whether a campaign_changes row records a setting changed while the campaign ran (a field of
// [scheduler]), not a growth (chainlab grow).
inline bool IsSettingChange(const ConfigChange& change) { return change.field.rfind("scheduler.", 0) == 0; }

// The campaign_changes rows of `db` (schema 4 or newer), oldest first: (at, change).
Result<std::vector<std::pair<std::string, ConfigChange>>> ReadCampaignChanges(Database& db);

// How Store::Commit has gone in this process (for the master's metrics, master/metrics.h).
struct CommitStats {
  std::int64_t commits = 0;  // commits that wrote something
  double seconds_sum = 0;    // their time, summed
  double last_seconds = 0;   // the last one's
  double last_ok_unix = 0;   // when Commit last succeeded (also with nothing to write); 0: never
  std::int64_t failures = 0;  // commits that failed
};

// The workers table, summed (for `chainlab status`).
struct WorkerSummary {
  std::int64_t seen = 0, accepted = 0, rejected = 0, verified = 0, disagreements = 0;
  std::int64_t self_confirmed = 0, unconfirmed = 0;  // schema 5
  std::int64_t keyed = 0;                            // workers that connected with a CURVE key
  std::vector<CutOffWorker> cut_off;
  // Evaluations set aside (answers and no decision): "run R, evaluation E: worker, worker, ...".
  std::vector<std::string> set_aside;
};

// One regime x trial group of runs, as `chainlab status` summarises it (from the run_state view).
struct TrialSummary {  // of one variant's runs of a trial
  int regime = 0;
  std::string morphology;
  int trial = 0;                // 0-based
  int variant = 0;              // index into the config's variants (0 without)
  double initial_distance = 0;  // m
  std::int64_t runs = 0, done = 0;
  double best_distance = 0, mean_distance = 0;  // m: the runs' target distances
  std::int64_t successes = 0, evaluations = 0, steps = 0;
  double cpu_seconds = 0;
};

class Store {
 public:
  enum class Access { kReadWrite, kReadOnly };
  // Opens or creates the database at `path`. Refuses, with an error naming the file and the
  // problem, a file that is not an SQLite database, an SQLite database of another application, and
  // a chainlab database of a newer schema. A new or empty file gets the schema; a database of an
  // older schema is migrated in place, in one transaction (unchanged if that fails), after a backup
  // of it beside it (MigrationBackupPath: PATH.schema-N.bak, store/backup.h; kept if one is there;
  // no migration if the backup fails). Before any of that (before any write), it refuses a damaged
  // file (SQLite's quick_check, store/integrity.h: the error says so and how to restore a copy).
  // kReadOnly (status, replay): never writes, creates or migrates; a missing or empty file is an
  // error and an older schema is read as it is (schema_version() says which).
  static Result<std::unique_ptr<Store>> Open(const std::string& path, Access access = Access::kReadWrite);
  int schema_version() const { return schema_version_; }
  const std::string& path() const { return db_.path(); }

  bool HasCampaign();
  // Creates the campaign and its runs in one transaction. REQUIRES: !HasCampaign().
  Status CreateCampaign(const CampaignConfig& config, const CampaignFingerprints& fingerprints,
                        std::string_view chainlab_version,
                        int protocol_version, const std::vector<RunState>& runs);
  Result<CampaignRecord> ReadCampaign() { return ReadCampaignRecord(db_); }

  // Grows the campaign from `current` (its stored config) to `grown` (campaign/growth.h; `changes`
  // from GrowthChanges), in one transaction, nothing written on error: run ids renumbered in every
  // table when runs per trial grow (GrownRunId), the added runs' initial rows, every run done by its
  // budget that the larger one leaves unspent back in the phase it stopped in, the campaign row and
  // config, and one campaign_changes row per change. Refuses (naming the run) a run done before
  // schema 4, which kept no phase to continue from. Nothing may be buffered.
  // `fingerprints`: the grown campaign's variants' model fingerprints (VariantFingerprints).
  Status GrowCampaign(const CampaignConfig& current, const CampaignConfig& grown,
                      const std::vector<ConfigChange>& changes, const std::vector<std::string>& fingerprints);
  // Each variant's model fingerprint as recorded (the variants table; before schema 6 the campaign's
  // one), in variant order.
  Result<std::vector<std::string>> RecordedVariantFingerprints();
  // The campaign_changes rows, oldest first (none before schema 4): growth, and settings changed
  // while the campaign ran (IsSettingChange).
  Result<std::vector<std::pair<std::string, ConfigChange>>> CampaignChanges();  // (at, change)
  // Records a setting the master changed by itself while the campaign ran (scheduler.confirm_machines
  // `auto` going to 2, docs/verification.md) as a campaign_changes row stamped now; written at once,
  // not buffered. REQUIRES: schema 4 or newer.
  Status RecordSettingChange(const ConfigChange& change);
  // Every run's last committed state, in run order. Errors name the run and what does not fit (a
  // run the config does not have, an unknown status, a parent genome of the wrong size).
  Result<std::vector<RunState>> LoadRuns(const CampaignConfig& config);

  // Buffers what one result did (the run's state after it, and the rows the transition adds).
  void RecordTransition(const CampaignConfig& config, const RunState& after, const PendingEvaluation& pending,
                        const EvaluationResult& result, const Transition& transition, std::string_view worker_id);
  // Buffers a run's state change without a result (e.g. done: budget spent).
  void RecordRunState(const RunState& state);
  void RecordWorker(const WorkerRecord& worker);
  // Adds to a worker's counts (and sets its last-seen time); the rejections also by rule.
  void RecordWorkerCounts(std::string_view worker_id, const WorkerCounts& counts);
  // Marks a worker cut off, with the reason (its key, recorded at hello, is refused from then on).
  void RecordCutOff(std::string_view worker_id, std::string_view reason);
  void RecordDisagreement(const DisagreementRecord& disagreement);
  // A worker refused at its Hello (counted per worker id and reason); never a cut-off.
  void RecordDoorRefusal(const DoorRefusalRecord& refusal);
  // Buffers a master_progress row stamped now.
  void RecordProgress(const ProgressRecord& progress);
  // Writes everything buffered in one transaction. On error nothing of the batch is written and
  // the buffer is kept, so that a later Commit can retry.
  Status Commit();
  // How the commits of this Store went so far.
  const CommitStats& commit_stats() const { return commit_stats_; }
  // How many records wait for the next Commit, of every kind (0: Commit has nothing to write).
  std::size_t buffered() const {
    return lineage_.size() + events_.size() + successes_.size() + reevaluations_.size() + evaluations_.size() +
           workers_.size() + conduct_.size() + cut_offs_.size() + disagreements_.size() + progress_.size() +
           refusals_.size() + dirty_runs_.size();
  }

  // Reads (store_queries.cc).
  // Per regime, trial and variant: by regime, then by the trial's initial distance (nearest first,
  // whatever the config's order: campaign_config.h TrialOrder), then by variant.
  Result<std::vector<TrialSummary>> TrialSummaries();
  // Speculative evaluation summed over the runs (zeros before schema 3).
  Result<SpeculationStats> SpeculationTotals();
  // The workers table summed over every worker, and the workers cut off (none before schema 3).
  Result<WorkerSummary> WorkerTotals();
  // Lifts cut-offs (store_lifts.cc), written at once in one transaction (not buffered; also beside
  // a running master, which reads them back with CutOffLifts): one cut_off_lifts row each, stamped
  // now, and each worker's row from status 'cut_off' to 'lifted' (a master started later does not
  // load it as cut off). REQUIRES: schema 6 or newer.
  Status RecordCutOffLifts(const std::vector<CutOffLift>& lifts);
  // The cut_off_lifts rows with an id above `after_id`, oldest first (none before schema 6).
  Result<std::vector<CutOffLift>> CutOffLifts(std::int64_t after_id = 0);
  // The workers refused at the door, the latest first (none before schema 4).
  Result<std::vector<DoorRefusalRecord>> DoorRefusals();
  // The latest master_progress row's time and what it said the runs wait for ("" if nothing; none
  // before schema 4 or before any row).
  struct LastProgress {
    double at = 0;
    std::string waiting;
  };
  Result<std::optional<LastProgress>> LatestProgress();

  // The parent run `run_id` had after generation `generation` (the last lineage entry adopted at
  // or before it; unset: its current parent); nullopt if it has none yet.
  Result<std::optional<RecordedController>> ParentAfterGeneration(const CampaignConfig& config, int run_id,
                                                                  std::optional<std::int64_t> generation);
  // Success `seq` of run `run_id` (-1: its last); nullopt if there is no such success.
  Result<std::optional<RecordedController>> Success(const CampaignConfig& config, int run_id, int seq);
  // The genome of lineage entry `ordinal` of a run: read from the nearest checkpoint at or before
  // it, then rebuilt by replaying the run's seeded mutations (common/run_seeds.h).
  Result<Genome> LineageGenome(const CampaignConfig& config, int run_id, std::int64_t ordinal);

  // A hash over the lineage, scaffold-event, success and re-evaluation tables, every column but CPU
  // and wall-clock times and the lineage's and successes' evaluation_ordinal (so equal for campaigns
  // that made the same decisions). Hex string. lineage_hash.cc lists the columns.
  Result<std::string> LineageHash();
  // The same over one run's rows, without their run id: equal for the same run (a place and a
  // variant) of two campaigns that number their runs differently (one grown, one created so).
  Result<std::string> RunLineageHash(int run_id);

 private:
  explicit Store(Database db) : db_(std::move(db)) {}
  Result<std::string> HashLineage(std::optional<int> run_id);  // of one run, or of all
  Status WriteBuffer();                // inside a transaction the caller opened
  Status WriteWorkerRows(double now);  // the workers' part of it (store_workers.cc)
  // The SET clause that rewrites workers.unconfirmed_runs (schema 5) from unconfirmed_results: the
  // runs, ascending, comma-separated, where the worker's results were applied unconfirmed
  // (store_workers.cc; also after a growth renumbers the runs).
  static const char* UnconfirmedRunsSet();
  void ClearBuffer();

  struct LineageRow {
    int run_id;
    LineageEntry entry;
    bool checkpoint;
    Genome genome;
    std::int64_t evaluation_ordinal;
  };
  struct EventRow {
    int run_id;
    int seq;
    ScaffoldEvent event;
    std::int64_t steps_spent;
    double cpu_spent;
  };
  struct SuccessRow {
    int run_id;
    int seq;
    SuccessEntry entry;
    std::int64_t steps_spent;
    double cpu_spent;
    std::int64_t evaluation_ordinal;
  };
  struct ReevaluationRow {
    int run_id;
    std::int64_t ordinal;
    std::int64_t generation;
    double target_distance;
    int evaluation_steps;
    double fitness;
    bool success;
    std::int64_t steps_spent;
    double cpu_spent;
  };
  struct EvaluationRow {
    int run_id;
    std::int64_t ordinal;
    EvaluationResult result;
    std::string worker;
  };

  Database db_;
  CommitStats commit_stats_;
  int schema_version_ = kSchemaVersion;
  // The variants rows of variants `from` .. of `config`, with their model fingerprints (one per
  // variant of `config`). Inside the caller's transaction.
  Status WriteVariants(const CampaignConfig& config, const std::vector<std::string>& fingerprints, int from);
  std::vector<LineageRow> lineage_;
  std::vector<EventRow> events_;
  std::vector<SuccessRow> successes_;
  std::vector<ReevaluationRow> reevaluations_;
  std::vector<EvaluationRow> evaluations_;
  std::vector<WorkerRecord> workers_;
  std::vector<std::pair<std::string, WorkerCounts>> conduct_;
  std::vector<std::pair<std::string, std::string>> cut_offs_;  // (worker id, reason)
  std::vector<DisagreementRecord> disagreements_;

  std::vector<DoorRefusalRecord> refusals_;
  std::vector<std::pair<double, ProgressRecord>> progress_;  // (time, record)
  std::vector<std::pair<int, RunState>> dirty_runs_;         // latest state per run, in first-touch order
  std::vector<int> dirty_index_;                             // run_id -> index into dirty_runs_, or -1
};

// Genome <-> blob: the genes as little-endian IEEE doubles.
std::vector<std::uint8_t> GenomeToBlob(const Genome& genome);
Result<Genome> GenomeFromBlob(const std::vector<std::uint8_t>& blob, GenomeShape shape);

}  // namespace chainlab
