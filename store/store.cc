#include "store/store.h"

#include <chrono>
#include <cstring>
#include <filesystem>
#include <ctime>

#include "common/clock.h"
#include "store/backup.h"
#include "store/integrity.h"

namespace chainlab {
namespace {


// The runs table's rng_state column: where the run's next draws come from (common/run_seeds.h), for
// people reading the table; nothing reads it back.
std::string RngState(const RunState& s) {
  return "derived: DeriveSeed(campaign seed, key " + std::to_string(s.seed_key()) + ", generation " +
         std::to_string(s.generation + 1) + ", mutation); evaluation " + std::to_string(s.evaluations);
}

std::string RunError(const std::string& path, int run_id, const std::string& what) {
  return "database '" + path + "': run " + std::to_string(run_id) + ": " + what;
}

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
  // A damaged file is refused before anything is written to it (store/integrity.h): no WAL switch,
  // no backup, no migration, no campaign.
  if (!read_only && HasSqliteHeader(path)) {
    if (Status s = RequireIntact(db, path); !s.ok()) return s;
  }
  auto schema = InspectSchema(db, path);
  if (!schema.ok()) return schema.status();
  if (schema.value().empty) {
    if (read_only) return Status::NotFound("'" + path + "' is empty: it holds no campaign");
    if (Status s = CreateSchema(db); !s.ok()) return s;
    store->schema_version_ = kSchemaVersion;
    return store;
  }
  const int version = schema.value().version;
  store->schema_version_ = version;
  if (read_only) return store;  // an older schema is read as it is (see schema_version())
  if (Status s = db.Exec("PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL;"); !s.ok()) return s;
  if (version < kSchemaVersion) {
    // A copy of the file as it was, beside it, before anything changes (a file there already is
    // kept: an earlier attempt's, of the same schema; anything else there is refused).
    const std::string backup = MigrationBackupPath(path, version);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(backup, ec)) {
      if (Status s = BackupDatabaseTo(db, backup, false); !s.ok()) {
        return Status::IoError("'" + path + "': not migrating from schema version " + std::to_string(version) +
                               " without a backup, the file is unchanged: " + s.message());
      }
    }
    if (Status s = MigrateSchema(db, version); !s.ok()) {
      return Status::IoError("'" + path + "': migrating from schema version " + std::to_string(version) +
                             " failed, the file is unchanged: " + s.message());
    }
    store->schema_version_ = kSchemaVersion;
  }
  return store;
}

bool Store::HasCampaign() {
  Statement q = db_.Prepare("SELECT count(*) FROM campaign");
  return q.ok() && q.Step() && q.Int(0) > 0;
}

Status Store::CreateCampaign(const CampaignConfig& config, const CampaignFingerprints& fingerprints,
                             std::string_view chainlab_version, int protocol_version,
                             const std::vector<RunState>& runs) {
  if (Status s = db_.Exec("BEGIN"); !s.ok()) return s;
  Statement insert = db_.Prepare(
      InsertSql("campaign", {"id", "name", "config_toml", "seed", "budget_unit", "budget_per_run", "total_runs",
                             "model_fingerprint", "numerics_fingerprint", "chainlab_version", "protocol_version",
                             "created_at"}));
  insert.Bind(":id", 1)
      .Bind(":name", config.name)
      .Bind(":config_toml", FormatCampaignConfig(config))
      .Bind(":seed", static_cast<std::int64_t>(config.seed))
      .Bind(":budget_unit", BudgetUnitName(config.budget_unit))
      .Bind(":budget_per_run", config.budget_per_run)
      .Bind(":total_runs", static_cast<std::int64_t>(runs.size()))
      .Bind(":model_fingerprint", fingerprints.model)
      .Bind(":numerics_fingerprint", fingerprints.numerics)
      .Bind(":chainlab_version", chainlab_version)
      .Bind(":protocol_version", protocol_version)
      .Bind(":created_at", IsoUtcNow());
  Status s = insert.Run();
  // (a campaign without variants: its one variant's fingerprint is the model's, if not given)
  if (s.ok()) {
    s = WriteVariants(config,
                      fingerprints.variants.empty() && config.variants.empty()
                          ? std::vector<std::string>{fingerprints.model}
                          : fingerprints.variants,
                      0);
  }
  for (const RunState& run : runs) RecordRunState(run);
  if (s.ok()) s = WriteBuffer();
  if (s.ok()) s = db_.Exec("COMMIT");
  ClearBuffer();  // on failure too: the buffered run rows belong to a campaign that was not created
  if (!s.ok()) db_.Exec("ROLLBACK");
  return s;
}

namespace {

// The campaign row's columns CampaignRecordFrom reads (numerics_fingerprint "" before schema 4).
std::string CampaignColumns(Database& db) {
  return "name, config_toml, model_fingerprint, chainlab_version, protocol_version, seed, total_runs, created_at, "
         "budget_unit, budget_per_run, " +
         std::string(HasColumn(db, "campaign", "numerics_fingerprint") ? "coalesce(numerics_fingerprint, '')"
                                                                       : "''") +
         " AS numerics_fingerprint";
}

CampaignRecord CampaignRecordFrom(const Statement& q) {
  CampaignRecord c;
  c.name = q.Text("name");
  c.config_toml = q.Text("config_toml");
  c.model_fingerprint = q.Text("model_fingerprint");
  c.chainlab_version = q.Text("chainlab_version");
  c.protocol_version = static_cast<int>(q.Int("protocol_version"));
  c.seed = static_cast<std::uint64_t>(q.Int("seed"));
  c.total_runs = static_cast<int>(q.Int("total_runs"));
  c.created_at = q.Text("created_at");
  c.budget_unit = q.Text("budget_unit");
  c.budget_per_run = q.Real("budget_per_run");
  c.numerics_fingerprint = q.Text("numerics_fingerprint");
  return c;
}

}  // namespace

Result<CampaignRecord> ReadCampaignRecord(Database& db) {
  Statement q = db.Prepare("SELECT " + CampaignColumns(db) + " FROM campaign WHERE id = 1");
  if (!q.ok() || !q.Step()) return Status::NotFound("database '" + db.path() + "' holds no campaign");
  CampaignRecord c = CampaignRecordFrom(q);
  if (!q.error().ok()) return q.error();
  return c;
}

namespace {

// The runs columns RunStateFrom reads. A schema-2 file opened read-only has no speculation columns
// (zeros); a run done before schema 4 kept no phase (NULL, read as "initial": it cannot be grown
// exactly); before schema 6 every run is of the one variant.
std::string RunStateColumns(int schema_version) {
  return "run_id, status, parent_genome, parent_fitness, target_distance, evaluation_steps, generation, "
         "generations_since_event, evaluations, steps_spent, cpu_seconds_spent, lineage_length, successes, "
         "easings, " +
         std::string(schema_version >= 3 ? "speculative_dispatched, speculative_applied, speculative_wasted, "
                                           "wasted_steps, wasted_cpu_seconds"
                                         : "0 AS speculative_dispatched, 0 AS speculative_applied, 0 AS "
                                           "speculative_wasted, 0 AS wasted_steps, 0.0 AS wasted_cpu_seconds") +
         ", " +
         std::string(schema_version >= 4 ? "coalesce(resume_status, 'initial')" : "'initial'") +
         " AS resume_status, " + std::string(schema_version >= 6 ? "variant" : "0 AS variant");
}

// Run `run_id`'s state from its runs row (RunStateColumns), over its initial state under `config`.
// Errors name the file and the run: an unknown status, a parent genome of the wrong size, another
// variant than the config numbers it as.
Result<RunState> RunStateFrom(const Statement& q, const CampaignConfig& config, int run_id, const std::string& path) {
  RunState s = InitialRunState(config, run_id);
  auto phase = ParseRunPhase(q.Text("status"));
  if (!phase.ok()) return Status::InvalidArgument(RunError(path, run_id, phase.status().message()));
  s.phase = phase.value();
  if (s.phase != RunPhase::kInitial) {
    auto genome = GenomeFromBlob(q.Blob("parent_genome"), s.parent.shape());
    if (!genome.ok()) return Status::InvalidArgument(RunError(path, run_id, genome.status().message()));
    s.parent = std::move(genome).value();
  }
  s.parent_fitness = q.Real("parent_fitness");
  s.target_distance = q.Real("target_distance");
  s.evaluation_steps = static_cast<int>(q.Int("evaluation_steps"));
  s.generation = q.Int("generation");
  s.generations_since_event = static_cast<int>(q.Int("generations_since_event"));
  s.evaluations = q.Int("evaluations");
  s.steps_spent = q.Int("steps_spent");
  s.cpu_seconds_spent = q.Real("cpu_seconds_spent");
  s.lineage_length = q.Int("lineage_length");
  s.successes = static_cast<int>(q.Int("successes"));
  s.easings = static_cast<int>(q.Int("easings"));
  s.speculation = {q.Int("speculative_dispatched"), q.Int("speculative_applied"), q.Int("speculative_wasted"),
                   q.Int("wasted_steps"), q.Real("wasted_cpu_seconds")};
  auto resume = ParseRunPhase(q.Text("resume_status"));
  if (!resume.ok()) return Status::InvalidArgument(RunError(path, run_id, resume.status().message()));
  s.resume_phase = resume.value();
  if (const std::int64_t variant = q.Int("variant"); variant != s.variant) {
    return Status::InvalidArgument(RunError(path, run_id, "is of variant " + std::to_string(variant) +
                                                              ", its config numbers it as variant " +
                                                              std::to_string(s.variant)));
  }
  if (!q.error().ok()) return q.error();
  return s;
}

}  // namespace

Result<std::vector<RunState>> Store::LoadRuns(const CampaignConfig& config) {
  Statement q = db_.Prepare("SELECT " + RunStateColumns(schema_version_) + " FROM runs ORDER BY run_id");
  if (!q.ok()) return q.error();
  std::vector<RunState> runs;
  while (q.Step()) {
    const int run_id = static_cast<int>(q.Int("run_id"));
    if (run_id != static_cast<int>(runs.size()) || run_id >= config.total_runs()) {
      return Status::InvalidArgument("database '" + db_.path() + "': run " + std::to_string(run_id) +
                                     " does not fit the campaign's config");
    }
    auto run = RunStateFrom(q, config, run_id, db_.path());
    if (!run.ok()) return run.status();
    runs.push_back(std::move(run).value());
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
    lineage_.push_back(
        {after.run_id, *t.adopted, checkpoint, checkpoint ? pending.genome : Genome(GenomeShape{}), pending.ordinal});
  }
  int seq = after.successes + after.easings - static_cast<int>(t.scaffold.size());
  for (const ScaffoldEvent& e : t.scaffold) {
    events_.push_back({after.run_id, seq++, e, after.steps_spent, after.cpu_seconds_spent});
  }
  if (t.success) {
    successes_.push_back(
        {after.run_id, after.successes - 1, *t.success, after.steps_spent, after.cpu_seconds_spent, pending.ordinal});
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

void Store::RecordProgress(const ProgressRecord& progress) { progress_.push_back({UnixSeconds(), progress}); }

Status Store::Commit() {
  if (buffered() == 0) {
    commit_stats_.last_ok_unix = UnixSeconds();
    return Status::Ok();
  }
  const auto start = std::chrono::steady_clock::now();
  auto failed = [&](Status s) {
    db_.Exec("ROLLBACK");
    ++commit_stats_.failures;
    return s;
  };
  if (Status s = db_.Exec("BEGIN IMMEDIATE"); !s.ok()) {
    ++commit_stats_.failures;
    return s;
  }
  if (Status s = WriteBuffer(); !s.ok()) return failed(s);
  if (Status s = db_.Exec("COMMIT"); !s.ok()) return failed(s);
  ClearBuffer();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ++commit_stats_.commits;
  commit_stats_.seconds_sum += seconds;
  commit_stats_.last_seconds = seconds;
  commit_stats_.last_ok_unix = UnixSeconds();
  return Status::Ok();
}

void Store::ClearBuffer() {
  lineage_.clear();
  events_.clear();
  successes_.clear();
  reevaluations_.clear();
  evaluations_.clear();
  workers_.clear();
  conduct_.clear();
  cut_offs_.clear();
  disagreements_.clear();
  progress_.clear();
  refusals_.clear();
  dirty_runs_.clear();
  dirty_index_.assign(dirty_index_.size(), -1);
}

Status Store::WriteBuffer() {
  Status status;
  auto check = [&status](Status s) {
    if (status.ok() && !s.ok()) status = s;
  };

  Statement lineage =
      db_.Prepare(InsertSql("lineage",
                            {"run_id", "ordinal", "generation", "fitness", "target_distance", "evaluation_steps",
                             "replaced_tau", "replaced_w", "replaced_theta", "replaced_n", "steps_spent",
                             "cpu_seconds_spent", "genome", "evaluation_ordinal"},
                            "REPLACE"));
  for (const LineageRow& row : lineage_) {
    const LineageEntry& e = row.entry;
    lineage.Bind(":run_id", row.run_id)
        .Bind(":ordinal", e.ordinal)
        .Bind(":generation", e.generation)
        .Bind(":fitness", e.fitness)
        .Bind(":target_distance", e.target_distance)
        .Bind(":evaluation_steps", e.evaluation_steps)
        .Bind(":replaced_tau", e.replacements[0])
        .Bind(":replaced_w", e.replacements[1])
        .Bind(":replaced_theta", e.replacements[2])
        .Bind(":replaced_n", e.replacements[3])
        .Bind(":steps_spent", e.steps_spent)
        .Bind(":cpu_seconds_spent", e.cpu_seconds_spent)
        .Bind(":evaluation_ordinal", row.evaluation_ordinal);
    if (row.checkpoint) {
      const auto blob = GenomeToBlob(row.genome);
      lineage.BindBlob(":genome", blob.data(), static_cast<int>(blob.size()));
    } else {
      lineage.BindNull(":genome");
    }
    check(lineage.Run());
  }
  Statement events =
      db_.Prepare(InsertSql("scaffold_events",
                            {"run_id", "seq", "kind", "generation", "distance_before", "distance_after", "steps_before",
                             "steps_after", "parent_fitness", "steps_spent", "cpu_seconds_spent"},
                            "REPLACE"));
  for (const EventRow& row : events_) {
    const ScaffoldEvent& e = row.event;
    events.Bind(":run_id", row.run_id)
        .Bind(":seq", row.seq)
        .Bind(":kind", e.kind == ScaffoldEvent::kHarden ? "harden" : "ease")
        .Bind(":generation", e.generation)
        .Bind(":distance_before", e.distance_before)
        .Bind(":distance_after", e.distance_after)
        .Bind(":steps_before", e.steps_before)
        .Bind(":steps_after", e.steps_after)
        .Bind(":parent_fitness", e.parent_fitness)
        .Bind(":steps_spent", row.steps_spent)
        .Bind(":cpu_seconds_spent", row.cpu_spent);
    check(events.Run());
  }
  Statement successes =
      db_.Prepare(InsertSql("successes",
                            {"run_id", "seq", "target_distance", "generation", "evaluation_steps", "fitness",
                             "first_success_step", "steps_spent", "cpu_seconds_spent", "genome", "evaluation_ordinal"},
                            "REPLACE"));
  for (const SuccessRow& row : successes_) {
    const SuccessEntry& e = row.entry;
    const auto blob = GenomeToBlob(e.genome);
    successes.Bind(":run_id", row.run_id)
        .Bind(":seq", row.seq)
        .Bind(":target_distance", e.target_distance)
        .Bind(":generation", e.generation)
        .Bind(":evaluation_steps", e.evaluation_steps)
        .Bind(":fitness", e.fitness)
        .Bind(":first_success_step", e.first_success_step)
        .Bind(":steps_spent", row.steps_spent)
        .Bind(":cpu_seconds_spent", row.cpu_spent)
        .BindBlob(":genome", blob.data(), static_cast<int>(blob.size()))
        .Bind(":evaluation_ordinal", row.evaluation_ordinal);
    check(successes.Run());
  }
  Statement reevaluations =
      db_.Prepare(InsertSql("reevaluations",
                            {"run_id", "ordinal", "generation", "target_distance", "evaluation_steps", "fitness",
                             "success", "steps_spent", "cpu_seconds_spent"},
                            "REPLACE"));
  for (const ReevaluationRow& row : reevaluations_) {
    reevaluations.Bind(":run_id", row.run_id)
        .Bind(":ordinal", row.ordinal)
        .Bind(":generation", row.generation)
        .Bind(":target_distance", row.target_distance)
        .Bind(":evaluation_steps", row.evaluation_steps)
        .Bind(":fitness", row.fitness)
        .Bind(":success", row.success ? 1 : 0)
        .Bind(":steps_spent", row.steps_spent)
        .Bind(":cpu_seconds_spent", row.cpu_spent);
    check(reevaluations.Run());
  }
  Statement evaluations =
      db_.Prepare(InsertSql("evaluations",
                            {"run_id", "ordinal", "fitness", "success", "steps_simulated", "early_stopped", "exploded",
                             "displacement", "cpu_seconds", "worker_id"},
                            "REPLACE"));
  for (const EvaluationRow& row : evaluations_) {
    const EvaluationResult& r = row.result;
    evaluations.Bind(":run_id", row.run_id)
        .Bind(":ordinal", row.ordinal)
        .Bind(":fitness", r.fitness)
        .Bind(":success", r.success ? 1 : 0)
        .Bind(":steps_simulated", r.steps_simulated)
        .Bind(":early_stopped", r.early_stopped ? 1 : 0)
        .Bind(":exploded", r.exploded ? 1 : 0)
        .Bind(":displacement", r.displacement)
        .Bind(":cpu_seconds", r.cpu_seconds)
        .Bind(":worker_id", row.worker);
    check(evaluations.Run());
  }
  Statement runs = db_.Prepare(InsertSql("runs",
                                         {"run_id",
                                          "regime",
                                          "morphology",
                                          "trial",
                                          "initial_distance",
                                          "run_index",
                                          "seed",
                                          "status",
                                          "parent_genome",
                                          "parent_fitness",
                                          "target_distance",
                                          "evaluation_steps",
                                          "generation",
                                          "generations_since_event",
                                          "evaluations",
                                          "steps_spent",
                                          "cpu_seconds_spent",
                                          "lineage_length",
                                          "successes",
                                          "easings",
                                          "rng_state",
                                          "updated_at",
                                          "speculative_dispatched",
                                          "speculative_applied",
                                          "speculative_wasted",
                                          "wasted_steps",
                                          "wasted_cpu_seconds",
                                          "resume_status",
                                          "variant"},
                                         "REPLACE"));
  const double now = UnixSeconds();
  for (const auto& [run_id, s] : dirty_runs_) {
    runs.Bind(":run_id", s.run_id)
        .Bind(":regime", s.regime)
        .Bind(":morphology", MorphologyName(s.morphology))
        .Bind(":trial", s.trial)
        .Bind(":initial_distance", s.initial_distance)
        .Bind(":run_index", s.index)
        .Bind(":variant", s.variant)
        .Bind(":seed", static_cast<std::int64_t>(s.campaign_seed))
        .Bind(":status", RunPhaseName(s.phase));
    if (s.phase == RunPhase::kDone) runs.Bind(":resume_status", RunPhaseName(s.resume_phase));
    else runs.BindNull(":resume_status");
    if (s.lineage_length > 0) {
      const auto blob = GenomeToBlob(s.parent);
      runs.BindBlob(":parent_genome", blob.data(), static_cast<int>(blob.size()));
    } else {
      runs.BindNull(":parent_genome");
    }
    runs.Bind(":parent_fitness", s.parent_fitness)
        .Bind(":target_distance", s.target_distance)
        .Bind(":evaluation_steps", s.evaluation_steps)
        .Bind(":generation", s.generation)
        .Bind(":generations_since_event", s.generations_since_event)
        .Bind(":evaluations", s.evaluations)
        .Bind(":steps_spent", s.steps_spent)
        .Bind(":cpu_seconds_spent", s.cpu_seconds_spent)
        .Bind(":lineage_length", s.lineage_length)
        .Bind(":successes", s.successes)
        .Bind(":easings", s.easings)
        .Bind(":rng_state", RngState(s))
        .Bind(":updated_at", now)
        .Bind(":speculative_dispatched", s.speculation.dispatched)
        .Bind(":speculative_applied", s.speculation.applied)
        .Bind(":speculative_wasted", s.speculation.wasted)
        .Bind(":wasted_steps", s.speculation.wasted_steps)
        .Bind(":wasted_cpu_seconds", s.speculation.wasted_cpu_seconds);
    check(runs.Run());
  }
  check(WriteWorkerRows(now));
  Statement progress = db_.Prepare(
      InsertSql("master_progress",
                {"at", "evaluations", "steps_spent", "cpu_seconds_spent", "runs_done", "workers", "slots", "waiting"},
                "REPLACE"));
  for (const auto& [at, p] : progress_) {
    progress.Bind(":at", at)
        .Bind(":evaluations", p.evaluations)
        .Bind(":steps_spent", p.steps_spent)
        .Bind(":cpu_seconds_spent", p.cpu_seconds_spent)
        .Bind(":runs_done", p.runs_done)
        .Bind(":workers", p.workers)
        .Bind(":slots", p.slots);
    if (p.waiting.empty()) progress.BindNull(":waiting");
    else progress.Bind(":waiting", p.waiting);
    check(progress.Run());
  }
  return status;
}

Status Store::WriteVariants(const CampaignConfig& config, const std::vector<std::string>& fingerprints, int from) {
  if (static_cast<int>(fingerprints.size()) != config.variant_count()) {
    return Status::InvalidArgument("campaign '" + config.name + "' has " + std::to_string(config.variant_count()) +
                                   " variant(s) but " + std::to_string(fingerprints.size()) + " model fingerprint(s)");
  }
  Statement insert = db_.Prepare(InsertSql("variants", {"variant", "name", "settings", "model_fingerprint"}));
  for (int v = from; v < config.variant_count(); ++v) {
    std::string settings;
    if (!config.variants.empty()) {
      for (const auto& [key, value] : config.variants[static_cast<std::size_t>(v)].settings) {
        settings += (settings.empty() ? "" : "\n") + key + " = " + ChoiceValueText(value);
      }
    }
    insert.Bind(":variant", v)
        .Bind(":name", VariantName(config, v))
        .Bind(":settings", settings)
        .Bind(":model_fingerprint", fingerprints[static_cast<std::size_t>(v)]);
    if (Status s = insert.Run(); !s.ok()) return s;
  }
  return Status::Ok();
}

Result<std::vector<std::string>> Store::RecordedVariantFingerprints() {
  std::vector<std::string> out;
  if (schema_version_ < 6) {
    auto record = ReadCampaign();
    if (!record.ok()) return record.status();
    out.push_back(record.value().model_fingerprint);
    return out;
  }
  Statement q = db_.Prepare("SELECT model_fingerprint FROM variants ORDER BY variant");
  if (!q.ok()) return q.error();
  while (q.Step()) out.push_back(q.Text("model_fingerprint"));
  if (!q.error().ok()) return q.error();
  return out;
}

Result<std::vector<std::string>> VariantFingerprints(const CampaignConfig& config, const std::string& model,
                                                     const ModelFingerprinter& fingerprint_of) {
  if (!fingerprint_of) {
    if (!config.variants.empty()) {
      return Status::InvalidArgument("campaign '" + config.name + "' has variants: their model fingerprints are needed");
    }
    return std::vector<std::string>{model};
  }
  std::vector<std::string> out;
  for (int v = 0; v < config.variant_count(); ++v) out.push_back(fingerprint_of(VariantConfig(config, v).model));
  return out;
}

}  // namespace chainlab
