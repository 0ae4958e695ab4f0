#include "cli/status_json.h"

#include <cmath>

#include "cli/campaign_progress.h"
#include "cli/summary.h"
#include "common/duration_text.h"
#include "store/progress_rate.h"

namespace chainlab {

using nlohmann::json;

namespace {

std::int64_t Centimetres(double metres) { return static_cast<std::int64_t>(std::llround(metres * 100)); }

}  // namespace

Result<json> StatusJson(Store& store, CampaignReader& reader, double now) {
  auto snapshot = reader.Snapshot(kRateWindowSeconds);
  if (!snapshot.ok()) return snapshot.status();
  const CampaignSnapshot& s = snapshot.value();
  const CampaignConfig& config = s.layout->config;
  const CampaignProgress p = ProgressOf(s, now);
  json out;
  out["campaign"] = {{"name", s.campaign.name},
                     {"seed", static_cast<std::int64_t>(s.campaign.seed)},
                     {"created_at", s.campaign.created_at},
                     {"chainlab_version", s.campaign.chainlab_version},
                     {"schema_version", s.layout->schema_version},
                     {"budget_unit", s.campaign.budget_unit},
                     {"budget_per_run", s.campaign.budget_per_run}};
  out["now"] = now;
  out["runs"] = {{"total", p.runs}, {"done", p.done}, {"active", p.active}};
  out["evaluations"] = s.totals.evaluations;

  auto trials = store.TrialSummaries();
  if (!trials.ok()) return trials.status();
  const std::vector<int> numbers = TrialNumbers(config);
  const std::vector<std::string> regime_names = RegimeNames(config);
  json rows = json::array();
  for (const TrialSummary& t : trials.value()) {
    rows.push_back({{"regime", t.regime},
                    {"regime_name", t.regime < static_cast<int>(regime_names.size()) ? regime_names[t.regime] : "?"},
                    {"morphology", t.morphology},
                    {"trial", t.trial < static_cast<int>(numbers.size()) ? numbers[t.trial] : t.trial + 1},
                    {"variant", t.variant < config.variant_count() ? VariantName(config, t.variant)
                                                                    : std::to_string(t.variant)},
                    {"initial_distance", t.initial_distance},
                    {"initial_cm", Centimetres(t.initial_distance)},
                    {"runs", t.runs},
                    {"done", t.done},
                    {"active", t.runs - t.done},
                    {"best_distance", t.best_distance},
                    {"best_cm", Centimetres(t.best_distance)},
                    {"mean_distance", t.mean_distance},
                    {"successes", t.successes},
                    {"evaluations", t.evaluations},
                    {"cpu_hours", t.cpu_seconds / 3600.0}});
  }
  out["trials"] = std::move(rows);

  out["budget"] = {{"unit", s.campaign.budget_unit},
                   {"per_run", config.budget_per_run},
                   {"total", p.budget_total},
                   {"used", p.budget_used},
                   {"spent", p.budget_share},
                   {"remaining", std::max(0.0, p.budget_total - p.budget_used)}};
  out["rate"] = p.rate ? json{{"evaluations_per_second", p.rate->evaluations_per_second},
                              {"budget_per_second", p.rate->budget_per_second},
                              {"window_seconds", p.rate->window_seconds}}
                       : json(nullptr);
  out["eta_seconds"] = p.eta_seconds ? json(*p.eta_seconds) : json(nullptr);
  out["eta"] = p.eta_seconds ? json(FormatDuration(*p.eta_seconds)) : json(nullptr);
  out["finished"] = p.finished;
  out["master"] = {{"last_progress_at", p.last_progress_at ? json(*p.last_progress_at) : json(nullptr)},
                   {"last_progress_seconds_ago",
                    p.last_progress_at ? json(now - *p.last_progress_at) : json(nullptr)},
                   {"running", p.master_running}};

  auto totals = store.WorkerTotals();
  if (!totals.ok()) return totals.status();
  const WorkerSummary& w = totals.value();
  json hosts = json::array();
  for (const HostWorkers& h : p.hosts) {
    hosts.push_back({{"host", h.host}, {"workers", h.workers}, {"slots", h.slots}, {"evaluations", h.evaluations}});
  }
  out["workers"] = {{"connected", p.workers}, {"slots", p.slots}, {"by_host", std::move(hosts)},
                    {"seen", w.seen},         {"keyed", w.keyed}};

  auto last = store.LatestProgress();
  if (!last.ok()) return last.status();
  out["waiting"] =
      last.value() && !last.value()->waiting.empty() ? json(last.value()->waiting) : json(nullptr);
  out["set_aside"] = w.set_aside;
  out["verification"] = {{"confirmed", w.verified},        {"self_confirmed", w.self_confirmed},
                         {"unconfirmed", w.unconfirmed},   {"accepted", w.accepted},
                         {"rejected", w.rejected},         {"disagreements", w.disagreements},
                         {"cut_off", w.cut_off.size()}};
  auto lifts = store.CutOffLifts();
  if (!lifts.ok()) return lifts.status();
  json lifted = json::array();
  for (const CutOffLift& l : lifts.value()) {
    lifted.push_back({{"at", l.at},
                      {"worker_id", l.worker_id},
                      {"machine", l.machine},
                      {"public_key", l.public_key.empty() ? json(nullptr) : json(l.public_key)},
                      {"note", l.note}});
  }
  out["cut_off_lifts"] = std::move(lifted);
  // Asked for by issue 27 and not in the database: evaluations in flight (the master holds them in
  // memory only; "active" counts the runs not done).
  out["not_recorded"] = json::array({"evaluations_in_flight"});
  return out;
}

}  // namespace chainlab
