#include "dashboard/campaign_reader.h"

#include <algorithm>
#include <cmath>

#include "store/campaign.h"

namespace chainlab {
namespace {

using nlohmann::json;

// The run columns every run listing shows (the run_state view).
constexpr const char* kRunColumns =
    "run_id, regime, morphology, trial, initial_distance, run_index, status, target_distance, successes, easings, "
    "evaluations, generation, steps_spent, cpu_seconds_spent, parent_fitness, lineage_length, evaluation_steps";

json RunRow(const Statement& q) {
  return {{"run_id", q.Int(0)},
          {"regime", q.Int(1)},
          {"morphology", q.Text(2)},
          {"trial", q.Int(3)},
          {"initial_distance", q.Real(4)},
          {"run_index", q.Int(5)},
          {"status", q.Text(6)},
          {"target_distance", q.Real(7)},
          {"successes", q.Int(8)},
          {"easings", q.Int(9)},
          {"evaluations", q.Int(10)},
          {"generation", q.Int(11)},
          {"steps_spent", q.Int(12)},
          {"cpu_seconds_spent", q.Real(13)},
          {"parent_fitness", q.Real(14)},
          {"lineage_length", q.Int(15)},
          {"evaluation_steps", q.Int(16)}};
}

}  // namespace

Result<std::unique_ptr<CampaignReader>> CampaignReader::Open(const std::string& path) {
  // The checks of `chainlab status`/`report` (and the config, parsed), through the store.
  auto campaign = OpenExistingCampaign(path);
  if (!campaign.ok()) return campaign.status();
  const int schema = campaign.value().store->schema_version();
  auto db = Database::Open(path, Database::Mode::kReadOnly);
  if (!db.ok()) return db.status();
  return std::unique_ptr<CampaignReader>(
      new CampaignReader(std::move(db).value(), std::move(campaign.value().config), schema));
}

template <typename T, typename Body>
Result<T> CampaignReader::InRead(Body&& body) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (Status s = db_.Exec("BEGIN"); !s.ok()) return s;
  Result<T> result = body();
  db_.Exec(result.ok() ? "COMMIT" : "ROLLBACK");  // a read transaction: nothing to commit but its end
  return result;
}

Result<std::int64_t> CampaignReader::DataVersion() {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement q = db_.Prepare("PRAGMA data_version");
  if (!q.ok() || !q.Step()) return db_.LastError("reading data_version");
  return q.Int(0);
}

Result<json> CampaignReader::Campaign(double now) {
  return InRead<json>([&]() -> Result<json> {
    json c;
    {
      Statement q = db_.Prepare(
          "SELECT name, seed, created_at, chainlab_version, config_toml, budget_unit, budget_per_run, total_runs "
          "FROM campaign WHERE id = 1");
      if (!q.ok() || !q.Step()) return db_.LastError("reading the campaign");
      c = {{"name", q.Text(0)},           {"seed", q.Int(1)},
           {"created_at", q.Text(2)},     {"chainlab_version", q.Text(3)},
           {"config_toml", q.Text(4)},    {"budget_unit", q.Text(5)},
           {"budget_per_run", q.Real(6)}, {"total_runs", q.Int(7)}};
    }
    c["schema_version"] = schema_version_;
    c["now"] = now;
    json regimes = json::array();
    for (Morphology m : config_.regimes) regimes.push_back(std::string(MorphologyName(m)));
    c["regimes"] = regimes;
    c["initial_distances"] = config_.initial_distances;
    c["runs_per_trial"] = config_.runs_per_trial;

    // Totals over the runs; the budget spent counts each run up to its budget.
    const bool steps = config_.budget_unit == BudgetUnit::kSteps;
    const double budget = config_.budget_per_run;
    {
      Statement q = db_.Prepare(
          "SELECT count(*), coalesce(sum(status = 'done'), 0), coalesce(sum(evaluations), 0), "
          "coalesce(sum(steps_spent), 0), coalesce(sum(cpu_seconds_spent), 0), coalesce(sum(successes), 0), "
          "coalesce(sum(easings), 0), coalesce(max(target_distance - initial_distance), 0), "
          "coalesce(sum(min(" +
          std::string(steps ? "steps_spent" : "cpu_seconds_spent") + ", :budget)), 0) FROM runs");
      q.Bind(":budget", budget);
      if (!q.ok() || !q.Step()) return db_.LastError("reading the runs");
      const std::int64_t runs = q.Int(0), done = q.Int(1);
      c["runs_done"] = done;
      c["runs_active"] = runs - done;
      c["evaluations"] = q.Int(2);
      c["steps_spent"] = q.Int(3);
      c["cpu_seconds_spent"] = q.Real(4);
      c["successes"] = q.Int(5);
      c["easings"] = q.Int(6);
      c["best_progress"] = q.Real(7);
      const double total = budget * static_cast<double>(runs);
      c["budget_spent"] = total > 0 ? q.Real(8) / total : 0.0;
      c["budget_remaining"] = std::max(0.0, total - q.Real(8));
    }

    // The rate over the last minute of the master's progress rows (schema 3).
    c["rate"] = nullptr;
    c["eta_seconds"] = c["runs_active"].get<std::int64_t>() == 0 ? json(0.0) : json(nullptr);
    c["master_seen_seconds_ago"] = nullptr;
    if (schema_version_ >= 3) {  // (the migration to 3 made master_progress)
      Statement last = db_.Prepare(
          "SELECT at, evaluations, steps_spent, cpu_seconds_spent FROM master_progress ORDER BY at DESC LIMIT 1");
      if (last.ok() && last.Step()) {
        const double at = last.Real(0);
        c["master_seen_seconds_ago"] = now - at;
        Statement first = db_.Prepare(
            "SELECT at, evaluations, steps_spent, cpu_seconds_spent FROM master_progress WHERE at >= :from "
            "ORDER BY at LIMIT 1");
        first.Bind(":from", at - kRateWindowSeconds);
        if (first.ok() && first.Step() && at > first.Real(0)) {
          const double span = at - first.Real(0);
          const double eval_rate = static_cast<double>(last.Int(1) - first.Int(1)) / span;
          const double budget_rate =
              steps ? static_cast<double>(last.Int(2) - first.Int(2)) / span : (last.Real(3) - first.Real(3)) / span;
          const bool running = now - at <= kMasterIdleSeconds;
          c["rate"] = {{"evaluations_per_second", eval_rate},
                       {"budget_per_second", budget_rate},
                       {"window_seconds", span},
                       {"as_of", at},
                       {"master_running", running}};
          if (running && budget_rate > 0 && c["runs_active"].get<std::int64_t>() > 0) {
            c["eta_seconds"] = c["budget_remaining"].get<double>() / budget_rate;
          }
        }
      }
    }

    // The workers, most recently seen first.
    json workers = json::array();
    int recent = 0, recent_slots = 0;
    {
      Statement q = db_.Prepare(
          "SELECT worker_id, host, pid, capacity, null_evaluator, first_seen, last_seen, evaluations, " +
          std::string(schema_version_ >= 3 ? "status" : "'ok'") + " FROM workers ORDER BY last_seen DESC LIMIT 200");
      if (!q.ok()) return q.error();
      while (q.Step()) {
        const double ago = now - q.Real(6);
        if (ago <= kWorkerRecentSeconds) {
          ++recent;
          recent_slots += static_cast<int>(q.Int(3));
        }
        workers.push_back({{"worker_id", q.Text(0)},
                           {"host", q.Text(1)},
                           {"pid", q.Int(2)},
                           {"slots", q.Int(3)},
                           {"null_evaluator", q.Int(4) != 0},
                           {"first_seen", q.Real(5)},
                           {"last_seen", q.Real(6)},
                           {"seen_seconds_ago", ago},
                           {"recent", ago <= kWorkerRecentSeconds},
                           {"evaluations", q.Int(7)},
                           {"status", q.Text(8)}});
      }
      if (!q.error().ok()) return q.error();
    }
    c["workers"] = std::move(workers);
    c["workers_recent"] = recent;
    c["slots_recent"] = recent_slots;
    return c;
  });
}

Result<json> CampaignReader::Runs() {
  return InRead<json>([&]() -> Result<json> {
    json runs = json::array();
    Statement q = db_.Prepare(std::string("SELECT ") + kRunColumns + " FROM run_state ORDER BY run_id");
    if (!q.ok()) return q.error();
    while (q.Step()) runs.push_back(RunRow(q));
    if (!q.error().ok()) return q.error();
    return runs;
  });
}

Result<std::optional<json>> CampaignReader::Run(int run_id) {
  return InRead<std::optional<json>>([&]() -> Result<std::optional<json>> {
    json out;
    {
      Statement q = db_.Prepare(std::string("SELECT ") + kRunColumns + " FROM run_state WHERE run_id = :id");
      q.Bind(":id", run_id);
      if (!q.Step()) {
        if (!q.error().ok()) return q.error();
        return std::optional<json>();
      }
      out["run"] = RunRow(q);
    }
    // Fig. 3a: the parent's fitness after every adoption and every re-evaluation, in evaluation order.
    json curve = json::array();
    {
      const std::string reevaluations =
          schema_version_ >= 2 ? " UNION ALL SELECT 'reevaluation', ordinal, generation, fitness, target_distance, "
                                 "steps_spent, cpu_seconds_spent FROM reevaluations WHERE run_id = :id"
                               : "";
      Statement q = db_.Prepare(
          "SELECT 'adoption', ordinal, generation, fitness, target_distance, steps_spent, cpu_seconds_spent "
          "FROM lineage WHERE run_id = :id" +
          reevaluations + " ORDER BY 6, 1");
      q.Bind(":id", run_id);
      if (!q.ok()) return q.error();
      while (q.Step()) {
        curve.push_back({{"kind", q.Text(0)},
                         {"ordinal", q.Int(1)},
                         {"generation", q.Int(2)},
                         {"fitness", q.Real(3)},
                         {"target_distance", q.Real(4)},
                         {"steps_spent", q.Int(5)},
                         {"cpu_seconds_spent", q.Real(6)}});
      }
      if (!q.error().ok()) return q.error();
    }
    out["curve"] = std::move(curve);
    json successes = json::array();
    {
      Statement q = db_.Prepare(
          "SELECT seq, target_distance, generation, evaluation_steps, fitness, first_success_step, steps_spent, "
          "cpu_seconds_spent FROM successes WHERE run_id = :id ORDER BY seq");
      q.Bind(":id", run_id);
      if (!q.ok()) return q.error();
      while (q.Step()) {
        successes.push_back({{"seq", q.Int(0)},
                             {"target_distance", q.Real(1)},
                             {"generation", q.Int(2)},
                             {"evaluation_steps", q.Int(3)},
                             {"fitness", q.Real(4)},
                             {"first_success_step", q.Int(5)},
                             {"steps_spent", q.Int(6)},
                             {"cpu_seconds_spent", q.Real(7)}});
      }
      if (!q.error().ok()) return q.error();
    }
    out["successes"] = std::move(successes);
    json events = json::array();
    {
      Statement q = db_.Prepare(
          "SELECT seq, kind, generation, distance_before, distance_after, steps_before, steps_after, parent_fitness, "
          "steps_spent, cpu_seconds_spent FROM scaffold_events WHERE run_id = :id ORDER BY seq");
      q.Bind(":id", run_id);
      if (!q.ok()) return q.error();
      while (q.Step()) {
        events.push_back({{"seq", q.Int(0)},
                          {"kind", q.Text(1)},
                          {"generation", q.Int(2)},
                          {"distance_before", q.Real(3)},
                          {"distance_after", q.Real(4)},
                          {"steps_before", q.Int(5)},
                          {"steps_after", q.Int(6)},
                          {"parent_fitness", q.Real(7)},
                          {"steps_spent", q.Int(8)},
                          {"cpu_seconds_spent", q.Real(9)}});
      }
      if (!q.error().ok()) return q.error();
    }
    out["events"] = std::move(events);
    return std::optional<json>(std::move(out));
  });
}

Result<Fig4Input> CampaignReader::Fig4Data() {
  return InRead<Fig4Input>([&]() -> Result<Fig4Input> {
    Fig4Input in;
    in.steps_budget = config_.budget_unit == BudgetUnit::kSteps;
    in.budget_per_run = config_.budget_per_run;
    in.regimes = static_cast<int>(config_.regimes.size());
    in.trials = config_.trials();
    {
      Statement q = db_.Prepare(
          "SELECT run_id, regime, trial, status, initial_distance, target_distance, steps_spent, cpu_seconds_spent "
          "FROM runs ORDER BY run_id");
      if (!q.ok()) return q.error();
      while (q.Step()) {
        Fig4Run r;
        r.run_id = static_cast<int>(q.Int(0));
        r.regime = static_cast<int>(q.Int(1));
        r.trial = static_cast<int>(q.Int(2));
        r.done = q.Text(3) == "done";
        r.initial_distance = q.Real(4);
        r.target_distance = q.Real(5);
        r.steps_spent = q.Int(6);
        r.cpu_seconds_spent = q.Real(7);
        in.runs.push_back(std::move(r));
      }
      if (!q.error().ok()) return q.error();
    }
    // The hardens of every run, in order (run ids are 0 .. n-1, in order above).
    Statement q = db_.Prepare(
        "SELECT run_id, distance_after, steps_spent, cpu_seconds_spent FROM scaffold_events WHERE kind = 'harden' "
        "ORDER BY run_id, seq");
    if (!q.ok()) return q.error();
    while (q.Step()) {
      const std::int64_t id = q.Int(0);
      if (id < 0 || id >= static_cast<std::int64_t>(in.runs.size()) || in.runs[id].run_id != id) {
        return Status::InvalidArgument("scaffold event of run " + std::to_string(id) + ", which the runs table lacks");
      }
      in.runs[id].hardens.push_back({q.Real(1), q.Int(2), q.Real(3)});
    }
    if (!q.error().ok()) return q.error();
    return in;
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
