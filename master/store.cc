#include "master/store.h"

#include "common/fnv_hash.h"
#include "common/mutation.h"
#include "common/rng.h"

#include <cstring>
#include <ctime>

namespace chainlab {
namespace {

// The schema of version 1; a new database gets it and then every migration below, so that a new
// and a migrated database are the same (docs/schema.md explains every table and column).
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE schema_version (version INTEGER NOT NULL);
CREATE TABLE campaign (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  name TEXT NOT NULL,
  config_toml TEXT NOT NULL,
  seed INTEGER NOT NULL,
  budget_unit TEXT NOT NULL,
  budget_per_run REAL NOT NULL,
  total_runs INTEGER NOT NULL,
  model_fingerprint TEXT NOT NULL,
  chainlab_version TEXT NOT NULL,
  protocol_version INTEGER NOT NULL,
  created_at TEXT NOT NULL
);
CREATE TABLE runs (
  run_id INTEGER PRIMARY KEY,
  regime INTEGER NOT NULL,
  morphology TEXT NOT NULL,
  trial INTEGER NOT NULL,
  initial_distance REAL NOT NULL,
  run_index INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  status TEXT NOT NULL,
  parent_genome BLOB,
  parent_fitness REAL NOT NULL,
  target_distance REAL NOT NULL,
  evaluation_steps INTEGER NOT NULL,
  generation INTEGER NOT NULL,
  generations_since_event INTEGER NOT NULL,
  evaluations INTEGER NOT NULL,
  steps_spent INTEGER NOT NULL,
  cpu_seconds_spent REAL NOT NULL,
  lineage_length INTEGER NOT NULL,
  successes INTEGER NOT NULL,
  easings INTEGER NOT NULL,
  rng_state TEXT NOT NULL,
  updated_at REAL NOT NULL
);
CREATE TABLE lineage (
  run_id INTEGER NOT NULL,
  ordinal INTEGER NOT NULL,
  generation INTEGER NOT NULL,
  fitness REAL NOT NULL,
  target_distance REAL NOT NULL,
  evaluation_steps INTEGER NOT NULL,
  replaced_tau INTEGER NOT NULL,
  replaced_w INTEGER NOT NULL,
  replaced_theta INTEGER NOT NULL,
  replaced_n INTEGER NOT NULL,
  steps_spent INTEGER NOT NULL,
  cpu_seconds_spent REAL NOT NULL,
  genome BLOB,
  PRIMARY KEY (run_id, ordinal)
) WITHOUT ROWID;
CREATE TABLE scaffold_events (
  run_id INTEGER NOT NULL,
  seq INTEGER NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('harden', 'ease')),
  generation INTEGER NOT NULL,
  distance_before REAL NOT NULL,
  distance_after REAL NOT NULL,
  steps_before INTEGER NOT NULL,
  steps_after INTEGER NOT NULL,
  parent_fitness REAL NOT NULL,
  steps_spent INTEGER NOT NULL,
  cpu_seconds_spent REAL NOT NULL,
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;
CREATE TABLE successes (
  run_id INTEGER NOT NULL,
  seq INTEGER NOT NULL,
  target_distance REAL NOT NULL,
  generation INTEGER NOT NULL,
  evaluation_steps INTEGER NOT NULL,
  fitness REAL NOT NULL,
  first_success_step INTEGER NOT NULL,
  steps_spent INTEGER NOT NULL,
  cpu_seconds_spent REAL NOT NULL,
  genome BLOB NOT NULL,
  PRIMARY KEY (run_id, seq)
);  -- a rowid table: its genome BLOBs fit in the row (an index b-tree would spill them)
CREATE TABLE workers (
  worker_id TEXT PRIMARY KEY,
  host TEXT NOT NULL,
  pid INTEGER NOT NULL,
  capacity INTEGER NOT NULL,
  null_evaluator INTEGER NOT NULL,
  first_seen REAL NOT NULL,
  last_seen REAL NOT NULL,
  evaluations INTEGER NOT NULL DEFAULT 0
);
CREATE TABLE evaluations (
  run_id INTEGER NOT NULL,
  ordinal INTEGER NOT NULL,
  fitness REAL NOT NULL,
  success INTEGER NOT NULL,
  steps_simulated INTEGER NOT NULL,
  early_stopped INTEGER NOT NULL,
  exploded INTEGER NOT NULL,
  displacement REAL NOT NULL,
  cpu_seconds REAL NOT NULL,
  worker_id TEXT NOT NULL,
  PRIMARY KEY (run_id, ordinal)
) WITHOUT ROWID;

CREATE VIEW run_state AS
SELECT run_id, regime, morphology, trial, initial_distance, run_index, status, target_distance,
       target_distance - initial_distance AS progress, evaluation_steps, parent_fitness, generation,
       evaluations, steps_spent, cpu_seconds_spent, lineage_length, successes, easings
FROM runs;

CREATE VIEW run_performance_hourly AS
WITH RECURSIVE hours(run_id, hour) AS (
  SELECT run_id, 0 FROM runs
  UNION ALL
  SELECT h.run_id, h.hour + 1 FROM hours h JOIN runs r ON r.run_id = h.run_id
  WHERE (h.hour + 1) * 3600.0 <= r.cpu_seconds_spent
)
SELECT h.run_id, h.hour, r.regime, r.morphology, r.trial, r.initial_distance,
       COALESCE((SELECT e.distance_after FROM scaffold_events e
                 WHERE e.run_id = h.run_id AND e.kind = 'harden' AND e.cpu_seconds_spent <= h.hour * 3600.0
                 ORDER BY e.seq DESC LIMIT 1), r.initial_distance) AS target_distance
FROM hours h JOIN runs r ON r.run_id = h.run_id;

CREATE VIEW run_performance_by_share AS
WITH RECURSIVE shares(share) AS (SELECT 0 UNION ALL SELECT share + 1 FROM shares WHERE share < 18)
SELECT r.run_id, s.share, r.regime, r.morphology, r.trial, r.initial_distance,
       COALESCE((SELECT e.distance_after FROM scaffold_events e
                 WHERE e.run_id = r.run_id AND e.kind = 'harden'
                   AND (CASE c.budget_unit WHEN 'steps' THEN e.steps_spent ELSE e.cpu_seconds_spent END)
                       <= s.share * c.budget_per_run / 18.0
                 ORDER BY e.seq DESC LIMIT 1), r.initial_distance) AS target_distance
FROM runs r CROSS JOIN shares s CROSS JOIN campaign c;
)sql";

// Migrations: kMigrations[v - 1] turns a database of schema v into schema v + 1 (run in one
// transaction by Store::Open, which then updates schema_version).
constexpr const char* kMigrations[] = {
    // 1 -> 2: the re-evaluations of parents (their fitness after each harden or ease, for Fig. 3a)
    // and the evaluation ordinal of lineage entries and successes (so that a replay uses the exact
    // ODE seed). Rows written before the migration keep NULL there.
    R"sql(
ALTER TABLE lineage ADD COLUMN evaluation_ordinal INTEGER;
ALTER TABLE successes ADD COLUMN evaluation_ordinal INTEGER;
CREATE TABLE reevaluations (  -- schema 2
  run_id INTEGER NOT NULL,
  ordinal INTEGER NOT NULL,
  generation INTEGER NOT NULL,
  target_distance REAL NOT NULL,
  evaluation_steps INTEGER NOT NULL,
  fitness REAL NOT NULL,
  success INTEGER NOT NULL,
  steps_spent INTEGER NOT NULL,
  cpu_seconds_spent REAL NOT NULL,
  PRIMARY KEY (run_id, ordinal)
) WITHOUT ROWID;
)sql",
};
static_assert(std::size(kMigrations) == kSchemaVersion - 1, "one migration per schema version step");

double Now() { return static_cast<double>(std::time(nullptr)); }

std::string IsoNow() {
  char buffer[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buffer;
}

std::string RngState(const RunState& s) {
  return "derived: DeriveSeed(campaign seed, run " + std::to_string(s.run_id) + ", generation " +
         std::to_string(s.generation + 1) + ", mutation); evaluation " + std::to_string(s.evaluations);
}

RunPhase ParsePhase(const std::string& name) {
  if (name == "initial") return RunPhase::kInitial;
  if (name == "child") return RunPhase::kChild;
  if (name == "reevaluate") return RunPhase::kReevaluate;
  return RunPhase::kDone;
}

// The lineage hash: FNV-1a over each value's bytes, strings and blobs followed by their length.
class Hasher {
 public:
  void Add(std::int64_t v) { hash_.Add(&v, sizeof v); }
  void Add(double v) { hash_.Add(&v, sizeof v); }
  void Add(const std::string& s) { hash_.Add(s); Add(static_cast<std::int64_t>(s.size())); }
  void Add(const std::vector<std::uint8_t>& b) { hash_.Add(b.data(), b.size()); Add(static_cast<std::int64_t>(b.size())); }
  std::string Hex() const { return hash_.Hex(); }

 private:
  Fnv1a64 hash_;
};

}  // namespace

std::vector<std::uint8_t> GenomeToBlob(const Genome& genome) {
  std::vector<std::uint8_t> blob(genome.size() * sizeof(double));
  std::memcpy(blob.data(), genome.genes().data(), blob.size());  // x86-64 and aarch64: little-endian
  return blob;
}

Result<Genome> GenomeFromBlob(const std::vector<std::uint8_t>& blob, GenomeShape shape) {
  if (blob.size() != shape.size() * sizeof(double)) {
    return Status::InvalidArgument("stored genome has " + std::to_string(blob.size()) + " bytes, expected " +
                                   std::to_string(shape.size() * sizeof(double)));
  }
  Genome genome(shape);
  std::memcpy(genome.genes().data(), blob.data(), blob.size());
  return genome;
}

Result<std::unique_ptr<Store>> Store::Open(const std::string& path, Access access) {
  const bool read_only = access == Access::kReadOnly;
  auto opened = Database::Open(path, read_only ? Database::Mode::kReadOnly : Database::Mode::kCreate);
  if (!opened.ok()) return opened.status();
  std::unique_ptr<Store> store(new Store(std::move(opened).value()));
  Database& db = store->db_;
  // Reading the header tells a non-database file apart ("file is not a database").
  std::int64_t application_id = 0;
  bool empty = false;
  {
    Statement app = db.Prepare("PRAGMA application_id");
    if (!app.ok() || !app.Step()) {
      return Status::InvalidArgument("'" + path + "' is not an SQLite database (or is corrupt): " +
                                     std::string(sqlite3_errmsg(db.handle())));
    }
    application_id = app.Int(0);
    Statement count = db.Prepare("SELECT count(*) FROM sqlite_schema");
    if (!count.ok() || !count.Step()) return db.LastError("reading the schema");
    empty = count.Int(0) == 0;
  }  // statements finalised: no read transaction stays open
  if (empty) {
    if (read_only) return Status::NotFound("'" + path + "' is empty: it holds no campaign");
    if (Status s = store->CreateSchema(); !s.ok()) return s;
    store->schema_version_ = kSchemaVersion;
    return store;
  }
  if (application_id != kApplicationId) {
    return Status::InvalidArgument("'" + path + "' is an SQLite database of another application, not a chainlab campaign");
  }
  std::int64_t schema = 0;
  {
    Statement version = db.Prepare("SELECT version FROM schema_version");
    if (!version.ok() || !version.Step()) {
      return Status::InvalidArgument("'" + path + "' is a chainlab database without a schema_version row (corrupt?)");
    }
    schema = version.Int(0);
  }
  if (schema > kSchemaVersion) {
    return Status::FailedPrecondition("'" + path + "' was made by a newer chainlab (schema version " +
                                      std::to_string(schema) + "; this one reads up to " +
                                      std::to_string(kSchemaVersion) + ")");
  }
  if (schema < 1) {
    return Status::InvalidArgument("'" + path + "' has schema version " + std::to_string(schema) +
                                   ", which no chainlab wrote (corrupt?)");
  }
  store->schema_version_ = static_cast<int>(schema);
  if (read_only) return store;  // an older schema is read as it is (see schema_version())
  if (Status s = db.Exec("PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL;"); !s.ok()) return s;
  if (schema < kSchemaVersion) {
    if (Status s = store->Migrate(static_cast<int>(schema)); !s.ok()) {
      return Status::IoError("'" + path + "': migrating from schema version " + std::to_string(schema) +
                                  " failed, the file is unchanged: " + s.message());
    }
    store->schema_version_ = kSchemaVersion;
  }
  return store;
}

Status Store::CreateSchema() {
  // 16 KiB pages pack the 1.7-2.8 kB genome BLOBs of the successes and runs tables several to a page
  // (with 4 KiB pages each took a page of its own, half empty). Set before the first table.
  if (Status s = db_.Exec("PRAGMA page_size = 16384; PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL;");
      !s.ok()) {
    return s;
  }
  if (Status s = db_.Exec("BEGIN"); !s.ok()) return s;
  Status s = db_.Exec(kSchemaV1);
  for (int from = 1; s.ok() && from < kSchemaVersion; ++from) s = db_.Exec(kMigrations[from - 1]);
  if (s.ok()) s = db_.Exec("INSERT INTO schema_version VALUES (" + std::to_string(kSchemaVersion) + ")");
  if (s.ok()) s = db_.Exec("PRAGMA application_id = " + std::to_string(kApplicationId));
  if (!s.ok()) {
    db_.Exec("ROLLBACK");
    return s;
  }
  return db_.Exec("COMMIT");
}

Status Store::Migrate(int from) {
  if (Status s = db_.Exec("BEGIN IMMEDIATE"); !s.ok()) return s;
  // Another process may have migrated the file since `from` was read: read it again under the lock.
  {
    Statement version = db_.Prepare("SELECT version FROM schema_version");
    if (version.ok() && version.Step()) from = static_cast<int>(version.Int(0));
  }
  Status s;
  for (int v = from; s.ok() && v < kSchemaVersion; ++v) s = db_.Exec(kMigrations[v - 1]);
  if (s.ok()) s = db_.Exec("UPDATE schema_version SET version = " + std::to_string(kSchemaVersion));
  if (s.ok()) s = db_.Exec("COMMIT");
  if (!s.ok()) db_.Exec("ROLLBACK");
  return s;
}

bool Store::HasCampaign() {
  Statement q = db_.Prepare("SELECT count(*) FROM campaign");
  return q.ok() && q.Step() && q.Int(0) > 0;
}

Status Store::CreateCampaign(const CampaignConfig& config, std::string_view fingerprint,
                             std::string_view chainlab_version, int protocol_version,
                             const std::vector<RunState>& runs) {
  if (Status s = db_.Exec("BEGIN"); !s.ok()) return s;
  Statement insert = db_.Prepare(
      "INSERT INTO campaign (id, name, config_toml, seed, budget_unit, budget_per_run, total_runs, "
      "model_fingerprint, chainlab_version, protocol_version, created_at) VALUES (1,?,?,?,?,?,?,?,?,?,?)");
  insert.Bind(1, config.name).Bind(2, FormatCampaignConfig(config)).Bind(3, static_cast<std::int64_t>(config.seed))
      .Bind(4, BudgetUnitName(config.budget_unit)).Bind(5, config.budget_per_run)
      .Bind(6, static_cast<std::int64_t>(runs.size())).Bind(7, fingerprint).Bind(8, chainlab_version)
      .Bind(9, static_cast<std::int64_t>(protocol_version)).Bind(10, IsoNow());
  Status s = insert.Run();
  for (const RunState& run : runs) RecordRunState(run);
  if (s.ok()) s = WriteBuffer();
  if (s.ok()) s = db_.Exec("COMMIT");
  ClearBuffer();  // on failure too: the buffered run rows belong to a campaign that was not created
  if (!s.ok()) db_.Exec("ROLLBACK");
  return s;
}

Result<CampaignRecord> Store::ReadCampaign() {
  Statement q = db_.Prepare(
      "SELECT name, config_toml, model_fingerprint, chainlab_version, protocol_version, seed, total_runs, "
      "created_at FROM campaign WHERE id = 1");
  if (!q.ok() || !q.Step()) return Status::NotFound("database '" + db_.path() + "' holds no campaign");
  CampaignRecord c;
  c.name = q.Text(0);
  c.config_toml = q.Text(1);
  c.model_fingerprint = q.Text(2);
  c.chainlab_version = q.Text(3);
  c.protocol_version = static_cast<int>(q.Int(4));
  c.seed = static_cast<std::uint64_t>(q.Int(5));
  c.total_runs = static_cast<int>(q.Int(6));
  c.created_at = q.Text(7);
  return c;
}

Result<std::vector<RunState>> Store::LoadRuns(const CampaignConfig& config) {
  Statement q = db_.Prepare(
      "SELECT run_id, status, parent_genome, parent_fitness, target_distance, evaluation_steps, generation, "
      "generations_since_event, evaluations, steps_spent, cpu_seconds_spent, lineage_length, successes, "
      "easings FROM runs ORDER BY run_id");
  if (!q.ok()) return q.error();
  std::vector<RunState> runs;
  while (q.Step()) {
    const int run_id = static_cast<int>(q.Int(0));
    if (run_id != static_cast<int>(runs.size()) || run_id >= config.total_runs()) {
      return Status::InvalidArgument("database '" + db_.path() + "': run " + std::to_string(run_id) +
                                     " does not fit the campaign's config");
    }
    RunState s = InitialRunState(config, run_id);
    s.phase = ParsePhase(q.Text(1));
    if (s.phase != RunPhase::kInitial) {
      auto genome = GenomeFromBlob(q.Blob(2), s.parent.shape());
      if (!genome.ok()) {
        return Status::InvalidArgument("database '" + db_.path() + "': run " + std::to_string(run_id) + ": " +
                                       genome.status().message());
      }
      s.parent = std::move(genome).value();
    }
    s.parent_fitness = q.Real(3);
    s.target_distance = q.Real(4);
    s.evaluation_steps = static_cast<int>(q.Int(5));
    s.generation = q.Int(6);
    s.generations_since_event = static_cast<int>(q.Int(7));
    s.evaluations = q.Int(8);
    s.steps_spent = q.Int(9);
    s.cpu_seconds_spent = q.Real(10);
    s.lineage_length = q.Int(11);
    s.successes = static_cast<int>(q.Int(12));
    s.easings = static_cast<int>(q.Int(13));
    runs.push_back(std::move(s));
  }
  if (!q.error().ok()) return q.error();
  if (static_cast<int>(runs.size()) != config.total_runs()) {
    return Status::InvalidArgument("database '" + db_.path() + "' has " + std::to_string(runs.size()) +
                                   " runs, its config says " + std::to_string(config.total_runs()));
  }
  return runs;
}

void Store::RecordRunState(const RunState& state) {
  if (static_cast<int>(dirty_index_.size()) <= state.run_id) dirty_index_.resize(state.run_id + 1, -1);
  int& index = dirty_index_[state.run_id];
  if (index < 0) {
    index = static_cast<int>(dirty_runs_.size());
    dirty_runs_.push_back({state.run_id, state});
  } else {
    dirty_runs_[index].second = state;
  }
}

void Store::RecordTransition(const CampaignConfig& config, const RunState& after, const PendingEvaluation& pending,
                             const EvaluationResult& result, const Transition& t, std::string_view worker_id) {
  if (t.adopted) {
    const bool checkpoint = t.adopted->ordinal % config.checkpoint_every == 0;
    lineage_.push_back({after.run_id, *t.adopted, checkpoint, checkpoint ? pending.genome : Genome(GenomeShape{}),
                        pending.ordinal});
  }
  int seq = after.successes + after.easings - static_cast<int>(t.scaffold.size());
  for (const ScaffoldEvent& e : t.scaffold) {
    events_.push_back({after.run_id, seq++, e, after.steps_spent, after.cpu_seconds_spent});
  }
  if (t.success) {
    successes_.push_back({after.run_id, after.successes - 1, *t.success, after.steps_spent, after.cpu_seconds_spent,
                          pending.ordinal});
  }
  if (t.reevaluated) {
    reevaluations_.push_back({after.run_id, pending.ordinal, after.generation, pending.target_distance, pending.steps,
                              result.fitness, result.success, after.steps_spent, after.cpu_seconds_spent});
  }
  if (config.record_evaluations) {
    evaluations_.push_back({after.run_id, pending.ordinal, result, std::string(worker_id)});
  }
  RecordRunState(after);
}

void Store::RecordWorker(const WorkerRecord& worker) { workers_.push_back(worker); }

void Store::RecordWorkerEvaluations(std::string_view worker_id, std::int64_t evaluations) {
  worker_counts_.push_back({std::string(worker_id), evaluations});
}

Status Store::Commit() {
  if (buffered() == 0 && workers_.empty() && worker_counts_.empty() && evaluations_.empty()) return Status::Ok();
  if (Status s = db_.Exec("BEGIN IMMEDIATE"); !s.ok()) return s;
  if (Status s = WriteBuffer(); !s.ok()) {
    db_.Exec("ROLLBACK");
    return s;
  }
  if (Status s = db_.Exec("COMMIT"); !s.ok()) {
    db_.Exec("ROLLBACK");
    return s;
  }
  ClearBuffer();
  return Status::Ok();
}

void Store::ClearBuffer() {
  lineage_.clear();
  events_.clear();
  successes_.clear();
  reevaluations_.clear();
  evaluations_.clear();
  workers_.clear();
  worker_counts_.clear();
  dirty_runs_.clear();
  dirty_index_.assign(dirty_index_.size(), -1);
}

Status Store::WriteBuffer() {
  Status status;
  auto check = [&status](Status s) { if (status.ok() && !s.ok()) status = s; };

  Statement lineage = db_.Prepare(
      "INSERT OR REPLACE INTO lineage VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  for (const LineageRow& row : lineage_) {
    const LineageEntry& e = row.entry;
    lineage.Bind(1, static_cast<std::int64_t>(row.run_id)).Bind(2, e.ordinal).Bind(3, e.generation).Bind(4, e.fitness)
        .Bind(5, e.target_distance).Bind(6, static_cast<std::int64_t>(e.evaluation_steps))
        .Bind(7, static_cast<std::int64_t>(e.replacements[0])).Bind(8, static_cast<std::int64_t>(e.replacements[1]))
        .Bind(9, static_cast<std::int64_t>(e.replacements[2])).Bind(10, static_cast<std::int64_t>(e.replacements[3]))
        .Bind(11, e.steps_spent).Bind(12, e.cpu_seconds_spent);
    if (row.checkpoint) {
      const auto blob = GenomeToBlob(row.genome);
      lineage.BindBlob(13, blob.data(), static_cast<int>(blob.size()));
    } else {
      lineage.BindNull(13);
    }
    lineage.Bind(14, row.evaluation_ordinal);
    check(lineage.Run());
  }
  Statement events = db_.Prepare("INSERT OR REPLACE INTO scaffold_events VALUES (?,?,?,?,?,?,?,?,?,?,?)");
  for (const EventRow& row : events_) {
    const ScaffoldEvent& e = row.event;
    events.Bind(1, static_cast<std::int64_t>(row.run_id)).Bind(2, static_cast<std::int64_t>(row.seq))
        .Bind(3, e.kind == ScaffoldEvent::kHarden ? "harden" : "ease").Bind(4, e.generation)
        .Bind(5, e.distance_before).Bind(6, e.distance_after).Bind(7, static_cast<std::int64_t>(e.steps_before))
        .Bind(8, static_cast<std::int64_t>(e.steps_after)).Bind(9, e.parent_fitness).Bind(10, row.steps_spent)
        .Bind(11, row.cpu_spent);
    check(events.Run());
  }
  Statement successes = db_.Prepare("INSERT OR REPLACE INTO successes VALUES (?,?,?,?,?,?,?,?,?,?,?)");
  for (const SuccessRow& row : successes_) {
    const SuccessEntry& e = row.entry;
    const auto blob = GenomeToBlob(e.genome);
    successes.Bind(1, static_cast<std::int64_t>(row.run_id)).Bind(2, static_cast<std::int64_t>(row.seq))
        .Bind(3, e.target_distance).Bind(4, e.generation).Bind(5, static_cast<std::int64_t>(e.evaluation_steps))
        .Bind(6, e.fitness).Bind(7, static_cast<std::int64_t>(e.first_success_step)).Bind(8, row.steps_spent)
        .Bind(9, row.cpu_spent).BindBlob(10, blob.data(), static_cast<int>(blob.size()))
        .Bind(11, row.evaluation_ordinal);
    check(successes.Run());
  }
  Statement reevaluations = db_.Prepare("INSERT OR REPLACE INTO reevaluations VALUES (?,?,?,?,?,?,?,?,?)");
  for (const ReevaluationRow& row : reevaluations_) {
    reevaluations.Bind(1, static_cast<std::int64_t>(row.run_id)).Bind(2, row.ordinal).Bind(3, row.generation)
        .Bind(4, row.target_distance).Bind(5, static_cast<std::int64_t>(row.evaluation_steps)).Bind(6, row.fitness)
        .Bind(7, static_cast<std::int64_t>(row.success)).Bind(8, row.steps_spent).Bind(9, row.cpu_spent);
    check(reevaluations.Run());
  }
  Statement evaluations = db_.Prepare("INSERT OR REPLACE INTO evaluations VALUES (?,?,?,?,?,?,?,?,?,?)");
  for (const EvaluationRow& row : evaluations_) {
    const EvaluationResult& r = row.result;
    evaluations.Bind(1, static_cast<std::int64_t>(row.run_id)).Bind(2, row.ordinal).Bind(3, r.fitness)
        .Bind(4, static_cast<std::int64_t>(r.success)).Bind(5, static_cast<std::int64_t>(r.steps_simulated))
        .Bind(6, static_cast<std::int64_t>(r.early_stopped)).Bind(7, static_cast<std::int64_t>(r.exploded))
        .Bind(8, r.displacement).Bind(9, r.cpu_seconds).Bind(10, row.worker);
    check(evaluations.Run());
  }
  Statement runs = db_.Prepare(
      "INSERT OR REPLACE INTO runs VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  const double now = Now();
  for (const auto& [run_id, s] : dirty_runs_) {
    runs.Bind(1, static_cast<std::int64_t>(s.run_id)).Bind(2, static_cast<std::int64_t>(s.regime))
        .Bind(3, MorphologyName(s.morphology)).Bind(4, static_cast<std::int64_t>(s.trial))
        .Bind(5, s.initial_distance).Bind(6, static_cast<std::int64_t>(s.index))
        .Bind(7, static_cast<std::int64_t>(s.campaign_seed))
        .Bind(8, RunPhaseName(s.phase));
    if (s.lineage_length > 0) {
      const auto blob = GenomeToBlob(s.parent);
      runs.BindBlob(9, blob.data(), static_cast<int>(blob.size()));
    } else {
      runs.BindNull(9);
    }
    runs.Bind(10, s.parent_fitness).Bind(11, s.target_distance).Bind(12, static_cast<std::int64_t>(s.evaluation_steps))
        .Bind(13, s.generation).Bind(14, static_cast<std::int64_t>(s.generations_since_event)).Bind(15, s.evaluations)
        .Bind(16, s.steps_spent).Bind(17, s.cpu_seconds_spent).Bind(18, s.lineage_length)
        .Bind(19, static_cast<std::int64_t>(s.successes)).Bind(20, static_cast<std::int64_t>(s.easings))
        .Bind(21, RngState(s)).Bind(22, now);
    check(runs.Run());
  }
  Statement workers = db_.Prepare(
      "INSERT INTO workers (worker_id, host, pid, capacity, null_evaluator, first_seen, last_seen) "
      "VALUES (?,?,?,?,?,?,?) ON CONFLICT(worker_id) DO UPDATE SET host = excluded.host, pid = excluded.pid, "
      "capacity = excluded.capacity, last_seen = excluded.last_seen");
  for (const WorkerRecord& w : workers_) {
    workers.Bind(1, w.worker_id).Bind(2, w.host).Bind(3, static_cast<std::int64_t>(w.pid))
        .Bind(4, static_cast<std::int64_t>(w.capacity)).Bind(5, static_cast<std::int64_t>(w.null_evaluator))
        .Bind(6, now).Bind(7, now);
    check(workers.Run());
  }
  Statement counts = db_.Prepare("UPDATE workers SET evaluations = evaluations + ?, last_seen = ? WHERE worker_id = ?");
  for (const auto& [id, n] : worker_counts_) {
    counts.Bind(1, n).Bind(2, now).Bind(3, id);
    check(counts.Run());
  }
  return status;
}

Result<Genome> Store::LineageGenome(const CampaignConfig& config, int run_id, std::int64_t ordinal) {
  Statement checkpoint = db_.Prepare(
      "SELECT ordinal, genome FROM lineage WHERE run_id = ? AND ordinal <= ? AND genome IS NOT NULL "
      "ORDER BY ordinal DESC LIMIT 1");
  checkpoint.Bind(1, static_cast<std::int64_t>(run_id)).Bind(2, ordinal);
  if (!checkpoint.Step()) {
    return Status::NotFound("run " + std::to_string(run_id) + " has no lineage entry " + std::to_string(ordinal));
  }
  const RunState initial = InitialRunState(config, run_id);
  auto genome = GenomeFromBlob(checkpoint.Blob(1), initial.parent.shape());
  if (!genome.ok()) return genome.status();
  Genome current = std::move(genome).value();
  Statement steps = db_.Prepare(
      "SELECT ordinal, generation FROM lineage WHERE run_id = ? AND ordinal > ? AND ordinal <= ? ORDER BY ordinal");
  steps.Bind(1, static_cast<std::int64_t>(run_id)).Bind(2, checkpoint.Int(0)).Bind(3, ordinal);
  std::int64_t reached = checkpoint.Int(0);
  while (steps.Step()) {
    // Entry k was the child of generation g: Mutate(entry k-1, the generation's generator).
    Rng rng(DeriveSeed(config.seed, static_cast<std::uint64_t>(run_id), static_cast<std::uint64_t>(steps.Int(1)),
                       SeedPurpose::kMutation));
    current = Mutate(current, config.rules.ranges, config.expected_replacements, rng).child;
    reached = steps.Int(0);
  }
  if (reached != ordinal) {
    return Status::NotFound("run " + std::to_string(run_id) + " has no lineage entry " + std::to_string(ordinal));
  }
  return current;
}

Result<std::string> Store::LineageHash() {
  Hasher h;
  Statement lineage = db_.Prepare(
      "SELECT run_id, ordinal, generation, fitness, target_distance, evaluation_steps, replaced_tau, replaced_w, "
      "replaced_theta, replaced_n, steps_spent, genome FROM lineage ORDER BY run_id, ordinal");
  while (lineage.Step()) {
    for (int c : {0, 1, 2, 5, 6, 7, 8, 9, 10}) h.Add(lineage.Int(c));
    h.Add(lineage.Real(3));
    h.Add(lineage.Real(4));
    h.Add(lineage.Blob(11));
  }
  Statement events = db_.Prepare(
      "SELECT run_id, seq, kind, generation, distance_before, distance_after, steps_before, steps_after, "
      "parent_fitness, steps_spent FROM scaffold_events ORDER BY run_id, seq");
  while (events.Step()) {
    for (int c : {0, 1, 3, 6, 7, 9}) h.Add(events.Int(c));
    h.Add(events.Text(2));
    for (int c : {4, 5, 8}) h.Add(events.Real(c));
  }
  Statement successes = db_.Prepare(
      "SELECT run_id, seq, target_distance, generation, evaluation_steps, fitness, first_success_step, "
      "steps_spent, genome FROM successes ORDER BY run_id, seq");
  while (successes.Step()) {
    for (int c : {0, 1, 3, 4, 6, 7}) h.Add(successes.Int(c));
    for (int c : {2, 5}) h.Add(successes.Real(c));
    h.Add(successes.Blob(8));
  }
  if (schema_version_ >= 2) {  // a schema-1 file opened read-only has no reevaluations table
    Statement reevaluations = db_.Prepare(
        "SELECT run_id, ordinal, generation, evaluation_steps, success, steps_spent, target_distance, fitness "
        "FROM reevaluations ORDER BY run_id, ordinal");
    while (reevaluations.Step()) {
      for (int c : {0, 1, 2, 3, 4, 5}) h.Add(reevaluations.Int(c));
      for (int c : {6, 7}) h.Add(reevaluations.Real(c));
    }
    if (!reevaluations.error().ok()) return reevaluations.error();
  }
  if (!lineage.error().ok()) return lineage.error();
  if (!events.error().ok()) return events.error();
  if (!successes.error().ok()) return successes.error();
  return h.Hex();
}

}  // namespace chainlab
