#include "store/campaign_reader.h"

#include "store/campaign.h"

namespace chainlab {
namespace {

// The run columns every run listing reads (the run_state view; before schema 6 it has no variant
// and no target_cm: 0, and the rounding schema 6's view defines).
std::string RunColumns(int schema_version) {
  return "SELECT run_id, regime, morphology, trial, initial_distance, run_index, status, target_distance, successes, "
         "easings, evaluations, generation, steps_spent, cpu_seconds_spent, parent_fitness, lineage_length, "
         "evaluation_steps, " +
         std::string(schema_version >= 6 ? "variant, target_cm" : "0, CAST(round(target_distance * 100) AS INTEGER)") +
         " FROM run_state";
}

RunRecord ReadRun(const Statement& q) {
  RunRecord r;
  r.run_id = q.Int(0);
  r.regime = q.Int(1);
  r.morphology = q.Text(2);
  r.trial = q.Int(3);
  r.initial_distance = q.Real(4);
  r.run_index = q.Int(5);
  r.status = q.Text(6);
  r.target_distance = q.Real(7);
  r.successes = q.Int(8);
  r.easings = q.Int(9);
  r.evaluations = q.Int(10);
  r.generation = q.Int(11);
  r.steps_spent = q.Int(12);
  r.cpu_seconds_spent = q.Real(13);
  r.parent_fitness = q.Real(14);
  r.lineage_length = q.Int(15);
  r.evaluation_steps = q.Int(16);
  r.variant = q.Int(17);
  r.target_cm = q.Int(18);
  return r;
}

ProgressPoint ReadProgress(const Statement& q) { return ProgressPoint{q.Real(0), q.Int(1), q.Int(2), q.Real(3)}; }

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
  Statement q = db_.Prepare("SELECT (SELECT version FROM schema_version), config_toml FROM campaign WHERE id = 1");
  if (!q.ok()) return q.error();
  if (!q.Step()) {
    if (!q.error().ok()) return q.error();
    return Status::NotFound("database '" + db_.path() + "' holds no campaign any more");
  }
  const int schema = static_cast<int>(q.Int(0));
  std::string toml = q.Text(1);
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
  if (Status s = ReadAll(q, variants,
                         [](const Statement& r) {
                           return VariantRecord{r.Int(0), r.Text(1), r.Text(2), r.Text(3)};
                         });
      !s.ok()) {
    return s;
  }
  return variants;
}

Result<std::vector<RunRecord>> CampaignReader::ReadRuns() {
  std::vector<RunRecord> runs;
  Statement q = db_.Prepare(RunColumns(layout_->schema_version) + " ORDER BY run_id");
  if (Status s = ReadAll(q, runs, ReadRun); !s.ok()) return s;
  return runs;
}

Result<std::int64_t> CampaignReader::DataVersion() {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement q = db_.Prepare("PRAGMA data_version");
  if (!q.ok() || !q.Step()) return db_.LastError("reading data_version");
  return q.Int(0);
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
          "SELECT count(*), coalesce(sum(status = 'done'), 0), coalesce(sum(evaluations), 0), "
          "coalesce(sum(steps_spent), 0), coalesce(sum(cpu_seconds_spent), 0), coalesce(sum(successes), 0), "
          "coalesce(sum(easings), 0), coalesce(max(target_distance - initial_distance), 0), "
          "coalesce(sum(min(" +
          std::string(steps ? "steps_spent" : "cpu_seconds_spent") + ", :budget)), 0) FROM runs");
      q.Bind(":budget", config.budget_per_run);
      if (!q.ok() || !q.Step()) return db_.LastError("reading the runs");
      RunTotals& t = s.totals;
      t.runs = q.Int(0);
      t.done = q.Int(1);
      t.evaluations = q.Int(2);
      t.steps_spent = q.Int(3);
      t.cpu_seconds_spent = q.Real(4);
      t.successes = q.Int(5);
      t.easings = q.Int(6);
      t.best_progress = q.Real(7);
      t.budget_used = q.Real(8);
    }
    if (schema_version >= 3) {  // (the migration to 3 made master_progress)
      constexpr const char* kColumns = "SELECT at, evaluations, steps_spent, cpu_seconds_spent FROM master_progress ";
      Statement last = db_.Prepare(std::string(kColumns) + "ORDER BY at DESC LIMIT 1");
      if (last.ok() && last.Step()) {
        s.last_progress = ReadProgress(last);
        Statement first = db_.Prepare(std::string(kColumns) + "WHERE at >= :from ORDER BY at LIMIT 1");
        first.Bind(":from", s.last_progress->at - window_seconds);
        if (first.ok() && first.Step()) s.window_progress = ReadProgress(first);
      }
    }
    Statement q = db_.Prepare(
        "SELECT worker_id, host, pid, capacity, null_evaluator, first_seen, last_seen, "
        "evaluations, " +
        std::string(schema_version >= 3 ? "status" : "'ok'") + " FROM workers ORDER BY last_seen DESC LIMIT :limit");
    q.Bind(":limit", kMaxWorkerRows);
    Status read = ReadAll(q, s.workers, [](const Statement& r) {
      return WorkerSeen{r.Text(0), r.Text(1), r.Int(2), r.Int(3), r.Int(4) != 0,
                        r.Real(5), r.Real(6), r.Int(7), r.Text(8)};
    });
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
      Statement q = db_.Prepare(RunColumns(layout_->schema_version) + " WHERE run_id = :id");
      q.Bind(":id", run_id);
      if (!q.Step()) {
        if (!q.error().ok()) return q.error();
        return std::optional<RunDetail>();
      }
      out.run = ReadRun(q);
    }
    // Fig. 3a: the parent's fitness after every adoption and every re-evaluation, in evaluation order.
    {
      const std::string reevaluations =
          layout_->schema_version >= 2
              ? " UNION ALL SELECT 'reevaluation', ordinal, generation, fitness, target_distance, "
                "steps_spent, cpu_seconds_spent FROM reevaluations WHERE run_id = :id"
              : "";
      Statement q = db_.Prepare(
          "SELECT 'adoption', ordinal, generation, fitness, target_distance, steps_spent, cpu_seconds_spent "
          "FROM lineage WHERE run_id = :id" +
          reevaluations + " ORDER BY 6, 1");
      q.Bind(":id", run_id);
      Status s = ReadAll(q, out.curve, [](const Statement& r) {
        return FitnessPoint{r.Text(0), r.Int(1), r.Int(2), r.Real(3), r.Real(4), r.Int(5), r.Real(6)};
      });
      if (!s.ok()) return s;
    }
    {
      Statement q = db_.Prepare(
          "SELECT seq, target_distance, generation, evaluation_steps, fitness, first_success_step, steps_spent, "
          "cpu_seconds_spent FROM successes WHERE run_id = :id ORDER BY seq");
      q.Bind(":id", run_id);
      Status s = ReadAll(q, out.successes, [](const Statement& r) {
        return SuccessRecord{r.Int(0), r.Real(1), r.Int(2), r.Int(3), r.Real(4), r.Int(5), r.Int(6), r.Real(7)};
      });
      if (!s.ok()) return s;
    }
    {
      Statement q = db_.Prepare(
          "SELECT seq, kind, generation, distance_before, distance_after, steps_before, steps_after, parent_fitness, "
          "steps_spent, cpu_seconds_spent FROM scaffold_events WHERE run_id = :id ORDER BY seq");
      q.Bind(":id", run_id);
      Status s = ReadAll(q, out.events, [](const Statement& r) {
        return ScaffoldEventRecord{r.Int(0), r.Text(1), r.Int(2),  r.Real(3), r.Real(4),
                                   r.Int(5), r.Int(6),  r.Real(7), r.Int(8),  r.Real(9)};
      });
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
    return std::optional<std::int64_t>(q.Int(0));
  });
}

}  // namespace chainlab
