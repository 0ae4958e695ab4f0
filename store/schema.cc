#include "store/schema.h"

#include <iterator>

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
    // 2 -> 3: speculative evaluation's accounting per run; the master's checks and verification of
    // worker results, and the workers it cut off; the progress of the master over time (for
    // `chainlab dashboard`). Existing rows get zeros and NULLs.
    R"sql(
ALTER TABLE runs ADD COLUMN speculative_dispatched INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN speculative_applied INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN speculative_wasted INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN wasted_steps INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN wasted_cpu_seconds REAL NOT NULL DEFAULT 0;
ALTER TABLE workers ADD COLUMN worker_group TEXT NOT NULL DEFAULT '';
ALTER TABLE workers ADD COLUMN public_key TEXT;
ALTER TABLE workers ADD COLUMN status TEXT NOT NULL DEFAULT 'ok';
ALTER TABLE workers ADD COLUMN cut_off_reason TEXT;
ALTER TABLE workers ADD COLUMN cut_off_at REAL;
ALTER TABLE workers ADD COLUMN results_rejected INTEGER NOT NULL DEFAULT 0;
ALTER TABLE workers ADD COLUMN results_verified INTEGER NOT NULL DEFAULT 0;
ALTER TABLE workers ADD COLUMN disagreements INTEGER NOT NULL DEFAULT 0;
CREATE TABLE worker_rejections (  -- schema 3
  worker_id TEXT NOT NULL,
  rule TEXT NOT NULL,
  count INTEGER NOT NULL,
  last_at REAL NOT NULL,
  PRIMARY KEY (worker_id, rule)
) WITHOUT ROWID;
CREATE TABLE disagreements (  -- schema 3
  id INTEGER PRIMARY KEY,
  at REAL NOT NULL,
  run_id INTEGER NOT NULL,
  ordinal INTEGER NOT NULL,
  worker_id TEXT NOT NULL,
  fitness REAL NOT NULL,
  success INTEGER NOT NULL,
  first_success_step INTEGER NOT NULL,
  steps_simulated INTEGER NOT NULL,
  agreed_fitness REAL,
  agreed_by TEXT,
  outcome TEXT NOT NULL
);
CREATE TABLE master_progress (  -- schema 3
  at REAL PRIMARY KEY,
  evaluations INTEGER NOT NULL,
  steps_spent INTEGER NOT NULL,
  cpu_seconds_spent REAL NOT NULL,
  runs_done INTEGER NOT NULL,
  workers INTEGER NOT NULL,
  slots INTEGER NOT NULL
);
)sql",
    // 3 -> 4: the numerics fingerprint a campaign was created with and each worker's (README,
    // "Determinism"), the worker's CPU and the address its connection came from; the workers refused
    // at the door; what the master waited for; the status a run done by its budget continues from;
    // and the changes a campaign was grown by. Existing rows
    // get NULLs: not recorded.
    R"sql(
ALTER TABLE campaign ADD COLUMN numerics_fingerprint TEXT;
ALTER TABLE workers ADD COLUMN numerics_fingerprint TEXT;
ALTER TABLE workers ADD COLUMN cpu TEXT;
ALTER TABLE workers ADD COLUMN peer_address TEXT;
ALTER TABLE master_progress ADD COLUMN waiting TEXT;
ALTER TABLE runs ADD COLUMN resume_status TEXT;
CREATE TABLE door_refusals (  -- schema 4
  worker_id TEXT NOT NULL,
  reason TEXT NOT NULL CHECK (reason IN ('numerics', 'model', 'protocol', 'null_evaluator', 'bad_hello')),
  host TEXT NOT NULL,
  cpu TEXT NOT NULL,
  detail TEXT NOT NULL,
  count INTEGER NOT NULL,
  first_at REAL NOT NULL,
  last_at REAL NOT NULL,
  PRIMARY KEY (worker_id, reason)
) WITHOUT ROWID;
CREATE TABLE campaign_changes (  -- schema 4
  id INTEGER PRIMARY KEY,
  at TEXT NOT NULL,
  field TEXT NOT NULL,
  old_value TEXT NOT NULL,
  new_value TEXT NOT NULL
);
)sql",
    // 4 -> 5: verification by machines (docs/verification.md): results a lone machine confirmed
    // itself, results applied unconfirmed and the runs they touched (per worker, so that a worker
    // found lying names the runs it may have moved). Existing rows get 0 and NULL: not recorded.
    R"sql(
ALTER TABLE workers ADD COLUMN results_self_confirmed INTEGER NOT NULL DEFAULT 0;
ALTER TABLE workers ADD COLUMN results_unconfirmed INTEGER NOT NULL DEFAULT 0;
ALTER TABLE workers ADD COLUMN unconfirmed_runs TEXT;
CREATE TABLE unconfirmed_results (  -- schema 5
  worker_id TEXT NOT NULL,
  run_id INTEGER NOT NULL,
  results INTEGER NOT NULL,
  first_ordinal INTEGER NOT NULL,
  last_ordinal INTEGER NOT NULL,
  PRIMARY KEY (worker_id, run_id)
) WITHOUT ROWID;
)sql",
    // 5 -> 6: variants (docs/config.md, "Variants"): each with the open choices it sets and its model
    // fingerprint, and the variant of every run (an existing campaign has one, "default"); the
    // cut-offs an operator lifted; run_state gains the variant and the distances in whole
    // centimetres of the scaffold's 0.01 m grid (a target distance is a sum of 0.01 m steps, so
    // 2.50 m may be stored as 2.4999999999999907: `target_cm >= 250` finds it).
    R"sql(
ALTER TABLE runs ADD COLUMN variant INTEGER NOT NULL DEFAULT 0;
CREATE TABLE variants (  -- schema 6
  variant INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  settings TEXT NOT NULL,
  model_fingerprint TEXT NOT NULL
);
INSERT INTO variants SELECT 0, 'default', '', model_fingerprint FROM campaign;
CREATE TABLE cut_off_lifts (  -- schema 6
  id INTEGER PRIMARY KEY,
  at TEXT NOT NULL,
  worker_id TEXT,
  public_key TEXT,
  machine TEXT,
  note TEXT NOT NULL
);
DROP VIEW run_state;
CREATE VIEW run_state AS
SELECT run_id, regime, morphology, trial, initial_distance, run_index, status, target_distance,
       target_distance - initial_distance AS progress, evaluation_steps, parent_fitness, generation,
       evaluations, steps_spent, cpu_seconds_spent, lineage_length, successes, easings, variant,
       CAST(round(initial_distance * 100) AS INTEGER) AS initial_cm,
       CAST(round(target_distance * 100) AS INTEGER) AS target_cm
FROM runs;
)sql",
};
static_assert(std::size(kMigrations) == kSchemaVersion - 1, "one migration per schema version step");

}  // namespace

Result<SchemaInfo> InspectSchema(Database& db, const std::string& path) {
  SchemaInfo info;
  std::int64_t application_id = 0;
  {
    // Reading the header tells a non-database file apart ("file is not a database").
    Statement app = db.Prepare("PRAGMA application_id");
    if (!app.ok() || !app.Step()) {
      return Status::InvalidArgument(
          "'" + path + "' is not an SQLite database (or is corrupt): " + std::string(sqlite3_errmsg(db.handle())));
    }
    application_id = app.Int(0);
    Statement count = db.Prepare("SELECT count(*) FROM sqlite_schema");
    if (!count.ok() || !count.Step()) return db.LastError("reading the schema");
    info.empty = count.Int(0) == 0;
  }  // statements finalised: no read transaction stays open
  if (info.empty) return info;
  if (application_id != kApplicationId) {
    return Status::InvalidArgument("'" + path +
                                   "' is an SQLite database of another application, not a chainlab campaign");
  }
  std::int64_t version = 0;
  {
    Statement row = db.Prepare("SELECT version FROM schema_version");
    if (!row.ok() || !row.Step()) {
      return Status::InvalidArgument("'" + path + "' is a chainlab database without a schema_version row (corrupt?)");
    }
    version = row.Int(0);
  }
  if (version > kSchemaVersion) {
    // Who made it, if its campaign row says (every schema has these two columns).
    std::string made_by;
    {
      Statement campaign = db.Prepare("SELECT chainlab_version, model_fingerprint FROM campaign");
      if (campaign.ok() && campaign.Step()) {
        made_by = ", by chainlab " + campaign.Text(0) + " with robot model " + campaign.Text(1);
      }
    }
    return Status::FailedPrecondition("'" + path + "' was made by a newer chainlab (schema version " +
                                      std::to_string(version) + made_by + "; this one reads up to " +
                                      std::to_string(kSchemaVersion) + "): open and resume it with that chainlab");
  }
  if (version < 1) {
    return Status::InvalidArgument("'" + path + "' has schema version " + std::to_string(version) +
                                   ", which no chainlab wrote (corrupt?)");
  }
  info.version = static_cast<int>(version);
  return info;
}

Status CreateSchema(Database& db) {
  // 16 KiB pages pack the 1.7-2.8 kB genome BLOBs of the successes and runs tables several to a page
  // (with 4 KiB pages each took a page of its own, half empty). Set before the first table.
  if (Status s = db.Exec("PRAGMA page_size = 16384; PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL;");
      !s.ok()) {
    return s;
  }
  if (Status s = db.Exec("BEGIN"); !s.ok()) return s;
  Status s = db.Exec(kSchemaV1);
  for (int from = 1; s.ok() && from < kSchemaVersion; ++from) s = db.Exec(kMigrations[from - 1]);
  if (s.ok()) s = db.Exec("INSERT INTO schema_version VALUES (" + std::to_string(kSchemaVersion) + ")");
  if (s.ok()) s = db.Exec("PRAGMA application_id = " + std::to_string(kApplicationId));
  if (!s.ok()) {
    db.Exec("ROLLBACK");
    return s;
  }
  return db.Exec("COMMIT");
}

Status MigrateSchema(Database& db, int from) {
  if (Status s = db.Exec("BEGIN IMMEDIATE"); !s.ok()) return s;
  {
    Statement version = db.Prepare("SELECT version FROM schema_version");
    if (version.ok() && version.Step()) from = static_cast<int>(version.Int(0));
  }
  Status s;
  for (int v = from; s.ok() && v < kSchemaVersion; ++v) s = db.Exec(kMigrations[v - 1]);
  if (s.ok()) s = db.Exec("UPDATE schema_version SET version = " + std::to_string(kSchemaVersion));
  if (s.ok()) s = db.Exec("COMMIT");
  if (!s.ok()) db.Exec("ROLLBACK");
  return s;
}

}  // namespace chainlab
