#include "dashboard/campaign_json.h"

#include <algorithm>
#include <cmath>

namespace chainlab {
namespace {

using nlohmann::json;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json RunRecordJson(const RunRecord& r) {
  return {{"run_id", r.run_id},
          {"regime", r.regime},
          {"morphology", r.morphology},
          {"trial", r.trial},
          {"initial_distance", r.initial_distance},
          {"run_index", r.run_index},
          {"variant", r.variant},
          {"status", r.status},
          {"target_distance", r.target_distance},
          {"target_cm", r.target_cm},
          {"successes", r.successes},
          {"easings", r.easings},
          {"evaluations", r.evaluations},
          {"generation", r.generation},
          {"steps_spent", r.steps_spent},
          {"cpu_seconds_spent", r.cpu_seconds_spent},
          {"parent_fitness", r.parent_fitness},
          {"lineage_length", r.lineage_length},
          {"evaluation_steps", r.evaluation_steps}};
}

json VariantsJson(const std::vector<VariantRecord>& variants) {
  json out = json::array();
  for (const VariantRecord& v : variants) {
    out.push_back({{"variant", v.variant}, {"name", v.name}, {"settings", v.settings}});
  }
  return out;
}

}  // namespace

json CampaignJson(const CampaignSnapshot& s, double now) {
  const CampaignConfig& config = s.layout->config;
  const CampaignRecord& o = s.campaign;
  json c = {{"name", o.name},
            {"seed", static_cast<std::int64_t>(o.seed)},  // as the column holds it
            {"created_at", o.created_at},
            {"chainlab_version", o.chainlab_version},
            {"config_toml", o.config_toml},
            {"budget_unit", o.budget_unit},
            {"budget_per_run", o.budget_per_run},
            {"total_runs", o.total_runs}};
  c["schema_version"] = s.layout->schema_version;
  c["layout_version"] = s.layout->version;
  c["now"] = now;
  c["variants"] = VariantsJson(s.variants);
  json regimes = json::array();
  for (Morphology m : config.regimes) regimes.push_back(std::string(MorphologyName(m)));
  c["regimes"] = regimes;
  c["initial_distances"] = config.initial_distances;
  c["runs_per_trial"] = config.runs_per_trial;
  c["trial_numbers"] = TrialNumbers(config);  // the paper's numbers where every distance is one of its seven
  c["regime_names"] = RegimeNames(config);    // the paper's numerals where each regime is a robot of its own
  json changes = json::array();  // how it was grown (`chainlab grow`)
  for (const auto& [at, change] : s.changes) {
    changes.push_back({{"at", at}, {"field", change.field}, {"old_value", change.old_value},
                       {"new_value", change.new_value}});
  }
  c["changes"] = changes;

  // Totals over the runs; the budget spent counts each run up to its budget.
  const RunTotals& t = s.totals;
  const double budget = config.budget_per_run;
  c["runs_done"] = t.done;
  c["runs_active"] = t.runs - t.done;
  c["evaluations"] = t.evaluations;
  c["steps_spent"] = t.steps_spent;
  c["cpu_seconds_spent"] = t.cpu_seconds_spent;
  c["successes"] = t.successes;
  c["easings"] = t.easings;
  c["best_progress"] = t.best_progress;
  const double total = budget * static_cast<double>(t.runs);
  c["budget_spent"] = total > 0 ? t.budget_used / total : 0.0;
  c["budget_remaining"] = std::max(0.0, total - t.budget_used);

  // The rate over the last minute of the master's progress rows (schema 3).
  const bool active = t.runs - t.done > 0;
  c["rate"] = nullptr;
  c["eta_seconds"] = active ? json(nullptr) : json(0.0);
  c["master_seen_seconds_ago"] = nullptr;
  if (s.last_progress) c["master_seen_seconds_ago"] = now - s.last_progress->at;
  if (const std::optional<ProgressRate> r = RateOf(s)) {
    const bool running = MasterRunning(s, now);
    c["rate"] = {{"evaluations_per_second", r->evaluations_per_second},
                 {"budget_per_second", r->budget_per_second},
                 {"window_seconds", r->window_seconds},
                 {"as_of", r->as_of},
                 {"master_running", running}};
    if (running && r->budget_per_second > 0 && active) {
      c["eta_seconds"] = c["budget_remaining"].get<double>() / r->budget_per_second;
    }
  }

  // The workers, most recently seen first.
  json workers = json::array();
  int recent = 0, recent_slots = 0;
  for (const WorkerSeen& w : s.workers) {
    const double ago = now - w.last_seen;
    if (ago <= kWorkerRecentSeconds) {
      ++recent;
      recent_slots += static_cast<int>(w.slots);
    }
    workers.push_back({{"worker_id", w.worker_id},
                       {"host", w.host},
                       {"pid", w.pid},
                       {"slots", w.slots},
                       {"null_evaluator", w.null_evaluator},
                       {"first_seen", w.first_seen},
                       {"last_seen", w.last_seen},
                       {"seen_seconds_ago", ago},
                       {"recent", ago <= kWorkerRecentSeconds},
                       {"evaluations", w.evaluations},
                       {"status", w.status}});
  }
  c["workers"] = std::move(workers);
  c["workers_recent"] = recent;
  c["slots_recent"] = recent_slots;
  return c;
}

json RunsJson(const std::vector<RunRecord>& runs) {
  json out = json::array();
  for (const RunRecord& r : runs) out.push_back(RunRecordJson(r));
  return out;
}

json RunJson(const RunDetail& run) {
  json curve = json::array();
  for (const FitnessPoint& p : run.curve) {
    curve.push_back({{"kind", p.kind},
                     {"ordinal", p.ordinal},
                     {"generation", p.generation},
                     {"fitness", p.fitness},
                     {"target_distance", p.target_distance},
                     {"steps_spent", p.steps_spent},
                     {"cpu_seconds_spent", p.cpu_seconds_spent}});
  }
  json successes = json::array();
  for (const SuccessRecord& s : run.successes) {
    successes.push_back({{"seq", s.seq},
                         {"target_distance", s.target_distance},
                         {"generation", s.generation},
                         {"evaluation_steps", s.evaluation_steps},
                         {"fitness", s.fitness},
                         {"first_success_step", s.first_success_step},
                         {"steps_spent", s.steps_spent},
                         {"cpu_seconds_spent", s.cpu_seconds_spent}});
  }
  json events = json::array();
  for (const ScaffoldEventRecord& e : run.events) {
    events.push_back({{"seq", e.seq},
                      {"kind", e.kind},
                      {"generation", e.generation},
                      {"distance_before", e.distance_before},
                      {"distance_after", e.distance_after},
                      {"steps_before", e.steps_before},
                      {"steps_after", e.steps_after},
                      {"parent_fitness", e.parent_fitness},
                      {"steps_spent", e.steps_spent},
                      {"cpu_seconds_spent", e.cpu_seconds_spent}});
  }
  return {{"run", RunRecordJson(run.run)},
          {"curve", std::move(curve)},
          {"successes", std::move(successes)},
          {"events", std::move(events)}};
}

json Fig4Json(const Fig4ByVariant& figures) {
  const CampaignConfig& config = figures.layout->config;
  json regimes = json::array();
  for (std::size_t g = 0; g < config.regimes.size(); ++g) {
    json trials = json::array();
    for (const int t : TrialOrder(config)) {  // by initial distance, whatever the config's order
      for (const Fig4& fig : figures.figures) {
        const Fig4Trial& trial = fig.regimes[g][static_cast<std::size_t>(t)];
        json cells = json::array();
        for (const Fig4Cell& c : trial.cells) {
          cells.push_back({{"mean", Number(c.mean)}, {"se", Number(c.se)}, {"n", c.n}, {"not_done", c.not_done}});
        }
        trials.push_back({{"trial", trial.trial},
                          {"variant", trial.variant},
                          {"initial_distance", config.initial_distances[static_cast<std::size_t>(t)]},
                          {"runs", trial.runs},
                          {"best_runs", trial.best_runs},
                          {"cells", std::move(cells)}});
      }
    }
    regimes.push_back(
        {{"regime", g}, {"morphology", std::string(MorphologyName(config.regimes[g]))}, {"trials", std::move(trials)}});
  }
  // Every variant's figure has the same points (they depend on the budget alone).
  const Fig4 none;
  const Fig4& first = figures.figures.empty() ? none : figures.figures.front();
  return {{"labels", first.labels},
          {"x_label", first.x_label},
          {"hourly", first.hourly},
          {"best_fraction", first.best_fraction},
          {"variants", VariantsJson(figures.variants)},
          {"regimes", std::move(regimes)}};
}

}  // namespace chainlab
