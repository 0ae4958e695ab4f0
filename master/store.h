// The campaign database: one SQLite file (WAL) holding the campaign, its runs' state, every parent
// each run adopted (the lineage), scaffold events, successes and the workers seen. The schema is
// documented table by table in docs/schema.md; kSchemaVersion and the migration procedure are there.
//
// Writes are buffered and committed together in one transaction (Commit), so the database always
// holds a state the master actually passed through: killing the master loses only the uncommitted
// results, which it recomputes, deterministically, on resume.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "master/campaign_config.h"
#include "master/hill_climber.h"
#include "master/sqlite_util.h"

namespace chainlab {

inline constexpr int kSchemaVersion = 2;
inline constexpr std::int64_t kApplicationId = 0x43484c42;  // "CHLB": marks a chainlab database

struct CampaignRecord {
  std::string name;
  std::string config_toml;
  std::string model_fingerprint;
  std::string chainlab_version;
  int protocol_version = 0;
  std::uint64_t seed = 0;
  int total_runs = 0;
  std::string created_at;
};

struct WorkerRecord {
  std::string worker_id;
  std::string host;
  int pid = 0;
  int capacity = 0;
  bool null_evaluator = false;
};

class Store {
 public:
  enum class Access { kReadWrite, kReadOnly };
  // Opens or creates the database at `path`. Refuses, with an error naming the file and the
  // problem, a file that is not an SQLite database, an SQLite database of another application, and
  // a chainlab database of a newer schema. A new or empty file gets the schema; a database of an
  // older schema is migrated in place, in one transaction (unchanged if that fails).
  // kReadOnly (status, replay): never writes, creates or migrates; a missing or empty file is an
  // error and an older schema is read as it is (schema_version() says which).
  static Result<std::unique_ptr<Store>> Open(const std::string& path, Access access = Access::kReadWrite);
  int schema_version() const { return schema_version_; }

  bool HasCampaign();
  // Creates the campaign and its runs in one transaction. REQUIRES: !HasCampaign().
  Status CreateCampaign(const CampaignConfig& config, std::string_view fingerprint,
                        std::string_view chainlab_version, int protocol_version,
                        const std::vector<RunState>& runs);
  Result<CampaignRecord> ReadCampaign();
  // Every run's last committed state, in run order.
  Result<std::vector<RunState>> LoadRuns(const CampaignConfig& config);

  // Buffers what one result did (the run's state after it, and the rows the transition adds).
  void RecordTransition(const CampaignConfig& config, const RunState& after, const PendingEvaluation& pending,
                        const EvaluationResult& result, const Transition& transition, std::string_view worker_id);
  // Buffers a run's state change without a result (e.g. done: budget spent).
  void RecordRunState(const RunState& state);
  void RecordWorker(const WorkerRecord& worker);
  void RecordWorkerEvaluations(std::string_view worker_id, std::int64_t evaluations);
  // Writes everything buffered in one transaction. On error nothing of the batch is written and
  // the buffer is kept, so that a later Commit can retry.
  Status Commit();
  std::size_t buffered() const {
    return lineage_.size() + events_.size() + successes_.size() + reevaluations_.size() + dirty_runs_.size();
  }

  // The genome of lineage entry `ordinal` of a run: read from the nearest checkpoint at or before
  // it, then rebuilt by replaying the run's seeded mutations.
  Result<Genome> LineageGenome(const CampaignConfig& config, int run_id, std::int64_t ordinal);
  // A hash over the lineage, scaffold-event, success and re-evaluation tables, every column but CPU
  // and wall-clock times and the lineage's and successes' evaluation_ordinal (so equal for campaigns
  // that made the same decisions). Hex string.
  Result<std::string> LineageHash();

  Database& db() { return db_; }

 private:
  explicit Store(Database db) : db_(std::move(db)) {}
  Status CreateSchema();
  Status Migrate(int from);  // from schema version `from` to kSchemaVersion, in one transaction
  Status WriteBuffer();  // inside a transaction the caller opened
  void ClearBuffer();

  struct LineageRow { int run_id; LineageEntry entry; bool checkpoint; Genome genome; std::int64_t evaluation_ordinal; };
  struct EventRow { int run_id; int seq; ScaffoldEvent event; std::int64_t steps_spent; double cpu_spent; };
  struct SuccessRow {
    int run_id; int seq; SuccessEntry entry; std::int64_t steps_spent; double cpu_spent; std::int64_t evaluation_ordinal;
  };
  struct ReevaluationRow {
    int run_id; std::int64_t ordinal; std::int64_t generation; double target_distance; int evaluation_steps;
    double fitness; bool success; std::int64_t steps_spent; double cpu_spent;
  };
  struct EvaluationRow { int run_id; std::int64_t ordinal; EvaluationResult result; std::string worker; };

  Database db_;
  int schema_version_ = kSchemaVersion;
  std::vector<LineageRow> lineage_;
  std::vector<EventRow> events_;
  std::vector<SuccessRow> successes_;
  std::vector<ReevaluationRow> reevaluations_;
  std::vector<EvaluationRow> evaluations_;
  std::vector<WorkerRecord> workers_;
  std::vector<std::pair<std::string, std::int64_t>> worker_counts_;
  std::vector<std::pair<int, RunState>> dirty_runs_;  // latest state per run, in first-touch order
  std::vector<int> dirty_index_;                      // run_id -> index into dirty_runs_, or -1
};

// Genome <-> blob: the genes as little-endian IEEE doubles.
std::vector<std::uint8_t> GenomeToBlob(const Genome& genome);
Result<Genome> GenomeFromBlob(const std::vector<std::uint8_t>& blob, GenomeShape shape);

}  // namespace chainlab
