#include "store/campaign_reader.h"

#include "store/campaign.h"

namespace chainlab {
namespace {

// The run_state columns RunRecordFrom reads, for every run listing (before schema 6 the view has
// no variant and no target_cm: 0, and the rounding schema 6's view defines).
std::string RunRecordColumns(int schema_version) {
  return "SELECT run_id, regime, morphology, trial, initial_distance, run_index, status, target_distance, successes, "
         "easings, evaluations, generation, steps_spent, cpu_seconds_spent, parent_fitness, lineage_length, "
         "evaluation_steps, " +
         std::string(schema_version >= 6 ? "variant, target_cm"
                                         : "0 AS variant, CAST(round(target_distance * 100) AS INTEGER) AS target_cm") +
         " FROM run_state";
}

RunRecord RunRecordFrom(const Statement& q) {
  RunRecord r;
  r.run_id = q.Int("run_id");
  r.regime = q.Int("regime");
  r.morphology = q.Text("morphology");
  r.trial = q.Int("trial");
  r.initial_distance = q.Real("initial_distance");
  r.run_index = q.Int("run_index");
  r.status = q.Text("status");
  r.target_distance = q.Real("target_distance");
  r.successes = q.Int("successes");
  r.easings = q.Int("easings");
  r.evaluations = q.Int("evaluations");
  r.generation = q.Int("generation");
  r.steps_spent = q.Int("steps_spent");
  r.cpu_seconds_spent = q.Real("cpu_seconds_spent");
  r.parent_fitness = q.Real("parent_fitness");
  r.lineage_length = q.Int("lineage_length");
  r.evaluation_steps = q.Int("evaluation_steps");
  r.variant = q.Int("variant");
  r.target_cm = q.Int("target_cm");
  return r;
}

// The master_progress columns ProgressPointFrom reads.
constexpr const char* kProgressPointColumns =
    "SELECT at, evaluations, steps_spent, cpu_seconds_spent FROM master_progress ";

ProgressPoint ProgressPointFrom(const Statement& q) {
  ProgressPoint p;
  p.at = q.Real("at");
  p.evaluations = q.Int("evaluations");
  p.steps_spent = q.Int("steps_spent");
  p.cpu_seconds_spent = q.Real("cpu_seconds_spent");
  return p;
}

// A variants row (all its columns: variant, name, settings, model_fingerprint).
VariantRecord VariantRecordFrom(const Statement& q) {
  VariantRecord v;
  v.variant = q.Int("variant");
  v.name = q.Text("name");
  v.settings = q.Text("settings");
  v.model_fingerprint = q.Text("model_fingerprint");
  return v;
}

// The workers columns WorkerSeenFrom reads (status "ok" before schema 3).
std::string WorkerSeenColumns(int schema_version) {
  return "SELECT worker_id, host, pid, capacity, null_evaluator, first_seen, last_seen, evaluations, " +
         std::string(schema_version >= 3 ? "status" : "'ok' AS status") + " FROM workers";
}

WorkerSeen WorkerSeenFrom(const Statement& q) {
  WorkerSeen w;
  w.worker_id = q.Text("worker_id");
  w.host = q.Text("host");
  w.pid = q.Int("pid");
  w.slots = q.Int("capacity");
  w.null_evaluator = q.Int("null_evaluator") != 0;
  w.first_seen = q.Real("first_seen");
  w.last_seen = q.Real("last_seen");
  w.evaluations = q.Int("evaluations");
  w.status = q.Text("status");
  return w;
}

// A lineage or reevaluations row as Fig. 3a's point (Run() selects kind, ordinal, generation,
// fitness, target_distance, steps_spent and cpu_seconds_spent of both).
FitnessPoint FitnessPointFrom(const Statement& q) {
  FitnessPoint p;
  p.kind = q.Text("kind");
  p.ordinal = q.Int("ordinal");
  p.generation = q.Int("generation");
  p.fitness = q.Real("fitness");
  p.target_distance = q.Real("target_distance");
  p.steps_spent = q.Int("steps_spent");
  p.cpu_seconds_spent = q.Real("cpu_seconds_spent");
  return p;
}

// The successes columns SuccessRecordFrom reads (all but run_id, genome and evaluation_ordinal).
constexpr const char* kSuccessRecordColumns =
    "SELECT seq, target_distance, generation, evaluation_steps, fitness, first_success_step, steps_spent, "
    "cpu_seconds_spent FROM successes ";

SuccessRecord SuccessRecordFrom(const Statement& q) {
  SuccessRecord r;
  r.seq = q.Int("seq");
  r.target_distance = q.Real("target_distance");
  r.generation = q.Int("generation");
  r.evaluation_steps = q.Int("evaluation_steps");
  r.fitness = q.Real("fitness");
  r.first_success_step = q.Int("first_success_step");
  r.steps_spent = q.Int("steps_spent");
  r.cpu_seconds_spent = q.Real("cpu_seconds_spent");
  return r;
}

// The scaffold_events columns ScaffoldEventRecordFrom reads (all but run_id).
constexpr const char* kScaffoldEventColumns =
    "SELECT seq, kind, generation, distance_before, distance_after, steps_before, steps_after, parent_fitness, "
    "steps_spent, cpu_seconds_spent FROM scaffold_events ";

ScaffoldEventRecord ScaffoldEventRecordFrom(const Statement& q) {
  ScaffoldEventRecord e;
  e.seq = q.Int("seq");
  e.kind = q.Text("kind");
  e.generation = q.Int("generation");
  e.distance_before = q.Real("distance_before");
  e.distance_after = q.Real("distance_after");
  e.steps_before = q.Int("steps_before");
  e.steps_after = q.Int("steps_after");
  e.parent_fitness = q.Real("parent_fitness");
  e.steps_spent = q.Int("steps_spent");
  e.cpu_seconds_spent = q.Real("cpu_seconds_spent");
  return e;
}

// Reads every row of `q` with `read`, appending to `out`; the statement's error, if any.
template <typename Row, typename Read>
Status ReadAll(Statement& q, std::vector<Row>& out, Read&& read) {
  if (!q.ok()) return q.error();
  while (q.Step()) out.push_back(read(q));
  return q.error();
}

}  // namespace

Result<std::unique_ptr<CampaignReader>> CampaignReader::Open(const std::string& path) {
  // The checks of `chainlab status`/`report` (and the config, parsed), through the store.
  auto campaign = OpenExistingCampaign(path);
  if (!campaign.ok()) return campaign.status();
  auto record = campaign.value().store->ReadCampaign();
  if (!record.ok()) return record.status();
  auto layout = std::make_shared<CampaignLayout>();
  layout->config = std::move(campaign.value().config);
  layout->config_toml = record.value().config_toml;
  layout->schema_version = campaign.value().store->schema_version();
  auto db = Database::Open(path, Database::Mode::kReadOnly);
  if (!db.ok()) return db.status();
  return std::unique_ptr<CampaignReader>(new CampaignReader(std::move(db).value(), std::move(layout)));
}

std::shared_ptr<const CampaignLayout> CampaignReader::layout() {
  std::lock_guard<std::mutex> lock(mutex_);
  return layout_;
}

template <typename T, typename Body>
Result<T> CampaignReader::InRead(Body&& body) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (Status s = db_.Exec("BEGIN"); !s.ok()) return s;
  Status followed = Follow();
  Result<T> result = followed.ok() ? body() : Result<T>(followed);
  db_.Exec(result.ok() ? "COMMIT" : "ROLLBACK");  // a read transaction: nothing to commit but its end
  return result;
}

Status CampaignReader::Follow() {
  // One row each: what a growth (or a migration by a newer chainlab) would have changed.
  Statement q = db_.Prepare(
      "SELECT (SELECT version FROM schema_version) AS schema_version, config_toml FROM campaign WHERE id = 1");
  if (!q.ok()) return q.error();
  if (!q.Step()) {
    if (!q.error().ok()) return q.error();
    return Status::NotFound("database '" + db_.path() + "' holds no campaign any more");
  }
  const int schema = static_cast<int>(q.Int("schema_version"));
  std::string toml = q.Text("config_toml");
  if (!q.error().ok()) return q.error();
  if (schema == layout_->schema_version && toml == layout_->config_toml) return Status::Ok();
  auto config = ParseCampaignConfig(toml, db_.path() + " (stored config)");
  if (!config.ok()) return config.status();
  auto next = std::make_shared<CampaignLayout>();
  next->config = std::move(config).value();
  next->config_toml = std::move(toml);
  next->schema_version = schema;
  next->version = layout_->version + 1;
  layout_ = std::move(next);
  return Status::Ok();
}

Result<std::vector<VariantRecord>> CampaignReader::ReadVariants() {
  std::vector<VariantRecord> variants;
  if (layout_->schema_version < 6) {  // the one variant of a campaign from before variants
    auto campaign = ReadCampaignRecord(db_);
    if (!campaign.ok()) return campaign.status();
    variants.push_back({0, kDefaultVariantName, "", campaign.value().model_fingerprint});
    return variants;
  }
  Statement q = db_.Prepare("SELECT variant, name, settings, model_fingerprint FROM variants ORDER BY variant");
  if (Status s = ReadAll(q, variants, VariantRecordFrom); !s.ok()) return s;
  return variants;
}

Result<std::vector<RunRecord>> CampaignReader::ReadRuns() {
  std::vector<RunRecord> runs;
  Statement q = db_.Prepare(RunRecordColumns(layout_->schema_version) + " ORDER BY run_id");
  if (Status s = ReadAll(q, runs, RunRecordFrom); !s.ok()) return s;
  return runs;
}

Result<std::int64_t> CampaignReader::DataVersion() {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement q = db_.Prepare("PRAGMA data_version");
  if (!q.ok() || !q.Step()) return db_.LastError("reading data_version");
  return q.Int(0);  // (the pragma's one value)
}

Result<CampaignSnapshot> CampaignReader::Snapshot(double window_seconds) {
  return InRead<CampaignSnapshot>([&]() -> Result<CampaignSnapshot> {
    CampaignSnapshot s;
    s.layout = layout_;
    const CampaignConfig& config = layout_->config;
    const int schema_version = layout_->schema_version;
    auto campaign = ReadCampaignRecord(db_);
    if (!campaign.ok()) return campaign.status();
    s.campaign = std::move(campaign).value();
    auto variants = ReadVariants();
    if (!variants.ok()) return variants.status();
    s.variants = std::move(variants).value();
    {
      const bool steps = config.budget_unit == BudgetUnit::kSteps;
      Statement q = db_.Prepare(
          "SELECT count(*) AS runs, coalesce(sum(status = 'done'), 0) AS done, coalesce(sum(evaluations), 0) AS "
          "evaluations, coalesce(sum(steps_spent), 0) AS steps_spent, coalesce(sum(cpu_seconds_spent), 0) AS "
          "cpu_seconds_spent, coalesce(sum(successes), 0) AS successes, coalesce(sum(easings), 0) AS easings, "
          "coalesce(max(target_distance - initial_distance), 0) AS best_progress, coalesce(sum(min(" +
          std::string(steps ? "steps_spent" : "cpu_seconds_spent") + ", :budget)), 0) AS budget_used FROM runs");
      q.Bind(":budget", config.budget_per_run);
      if (!q.ok() || !q.Step()) return db_.LastError("reading the runs");
      RunTotals& t = s.totals;
      t.runs = q.Int("runs");
      t.done = q.Int("done");
      t.evaluations = q.Int("evaluations");
      t.steps_spent = q.Int("steps_spent");
      t.cpu_seconds_spent = q.Real("cpu_seconds_spent");
      t.successes = q.Int("successes");
      t.easings = q.Int("easings");
      t.best_progress = q.Real("best_progress");
      t.budget_used = q.Real("budget_used");
      if (!q.error().ok()) return q.error();
    }
    if (schema_version >= 3) {  // (the migration to 3 made master_progress)
      Statement last = db_.Prepare(std::string(kProgressPointColumns) + "ORDER BY at DESC LIMIT 1");
      if (last.ok() && last.Step()) {
        s.last_progress = ProgressPointFrom(last);
        Statement first = db_.Prepare(std::string(kProgressPointColumns) + "WHERE at >= :from ORDER BY at LIMIT 1");
        first.Bind(":from", s.last_progress->at - window_seconds);
        if (first.ok() && first.Step()) s.window_progress = ProgressPointFrom(first);
      }
    }
    Statement q = db_.Prepare(WorkerSeenColumns(schema_version) + " ORDER BY last_seen DESC LIMIT :limit");
    q.Bind(":limit", kMaxWorkerRows);
    Status read = ReadAll(q, s.workers, WorkerSeenFrom);
    if (!read.ok()) return read;
    if (schema_version >= 4) {
      auto changes = ReadCampaignChanges(db_);
      if (!changes.ok()) return changes.status();
      s.changes = std::move(changes).value();
    }
    return s;
  });
}

Result<std::vector<RunRecord>> CampaignReader::Runs() {
  return InRead<std::vector<RunRecord>>([&] { return ReadRuns(); });
}

Result<VariantRuns> CampaignReader::Variants() {
  return InRead<VariantRuns>([&]() -> Result<VariantRuns> {
    VariantRuns out;
    out.layout = layout_;
    auto variants = ReadVariants();
    if (!variants.ok()) return variants.status();
    out.variants = std::move(variants).value();
    auto runs = ReadRuns();
    if (!runs.ok()) return runs.status();
    out.runs = std::move(runs).value();
    return out;
  });
}

Result<std::optional<RunDetail>> CampaignReader::Run(int run_id) {
  return InRead<std::optional<RunDetail>>([&]() -> Result<std::optional<RunDetail>> {
    RunDetail out;
    {
      Statement q = db_.Prepare(RunRecordColumns(layout_->schema_version) + " WHERE run_id = :id");
      q.Bind(":id", run_id);
      if (!q.Step()) {
        if (!q.error().ok()) return q.error();
        return std::optional<RunDetail>();
      }
      out.run = RunRecordFrom(q);
      if (!q.error().ok()) return q.error();
    }
    // Fig. 3a: the parent's fitness after every adoption and every re-evaluation, in evaluation order.
    {
      const std::string reevaluations =
          layout_->schema_version >= 2
              ? " UNION ALL SELECT 'reevaluation', ordinal, generation, fitness, target_distance, "
                "steps_spent, cpu_seconds_spent FROM reevaluations WHERE run_id = :id"
              : "";
      Statement q = db_.Prepare(
          "SELECT 'adoption' AS kind, ordinal, generation, fitness, target_distance, steps_spent, cpu_seconds_spent "
          "FROM lineage WHERE run_id = :id" +
          reevaluations + " ORDER BY 6, 1");
      q.Bind(":id", run_id);
      Status s = ReadAll(q, out.curve, FitnessPointFrom);
      if (!s.ok()) return s;
    }
    {
      Statement q = db_.Prepare(std::string(kSuccessRecordColumns) + "WHERE run_id = :id ORDER BY seq");
      q.Bind(":id", run_id);
      Status s = ReadAll(q, out.successes, SuccessRecordFrom);
      if (!s.ok()) return s;
    }
    {
      Statement q = db_.Prepare(std::string(kScaffoldEventColumns) + "WHERE run_id = :id ORDER BY seq");
      q.Bind(":id", run_id);
      Status s = ReadAll(q, out.events, ScaffoldEventRecordFrom);
      if (!s.ok()) return s;
    }
    return std::optional<RunDetail>(std::move(out));
  });
}

Result<Fig4ByVariant> CampaignReader::Fig4Tables() {
  return InRead<Fig4ByVariant>([&]() -> Result<Fig4ByVariant> {
    Fig4ByVariant out;
    out.layout = layout_;
    const CampaignConfig& config = layout_->config;
    auto variants = ReadVariants();
    if (!variants.ok()) return variants.status();
    out.variants = std::move(variants).value();
    for (const VariantRecord& v : out.variants) {
      // Before schema 6 the runs have no variant column: the one variant's figure is every run's.
      auto fig =
          ReadFig4(db_, static_cast<int>(config.regimes.size()), config.trials(),
                   layout_->schema_version >= 6 ? std::optional<int>(static_cast<int>(v.variant)) : std::nullopt);
      if (!fig.ok()) return fig.status();
      out.figures.push_back(std::move(fig).value());
    }
    return out;
  });
}

Result<std::optional<std::int64_t>> CampaignReader::GenerationOf(int run_id, bool success, std::int64_t number) {
  return InRead<std::optional<std::int64_t>>([&]() -> Result<std::optional<std::int64_t>> {
    Statement q = db_.Prepare(success ? "SELECT generation FROM successes WHERE run_id = :run AND seq = :number"
                                      : "SELECT generation FROM lineage WHERE run_id = :run AND ordinal = :number");
    q.Bind(":run", run_id).Bind(":number", number);
    if (!q.Step()) {
      if (!q.error().ok()) return q.error();
      return std::optional<std::int64_t>();
    }
    return std::optional<std::int64_t>(q.Int("generation"));
  });
}

}  // namespace chainlab
