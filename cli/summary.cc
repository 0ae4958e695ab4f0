#include "cli/summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/clock.h"
#include "common/net_address.h"

namespace chainlab {

Result<std::string> FormatSummary(Store& store) {
  auto campaign = store.ReadCampaign();
  if (!campaign.ok()) return campaign.status();
  auto trials = store.TrialSummaries();
  if (!trials.ok()) return trials.status();
  const CampaignRecord& c = campaign.value();
  auto config = ParseCampaignConfig(c.config_toml, store.path() + " (stored config)");
  if (!config.ok()) return config.status();
  const std::vector<int> trial_numbers = TrialNumbers(config.value());  // the paper's, where it can
  const std::vector<std::string> regime_names = RegimeNames(config.value());
  std::string out = "campaign '" + c.name + "' (seed " + std::to_string(c.seed) + ", created " + c.created_at +
                    " by chainlab " + c.chainlab_version + ", protocol " + std::to_string(c.protocol_version) + ")\n";
  out += "model " + c.model_fingerprint + ", numerics " +
         (c.numerics_fingerprint.empty() ? std::string("not recorded (created before schema 4)")
                                         : c.numerics_fingerprint) +
         "\n";
  char line[320];
  // A variant column only where the campaign has variants: one row per variant of each trial.
  const bool variants = !config.value().variants.empty();
  std::size_t width = 7;
  for (int v = 0; variants && v < config.value().variant_count(); ++v) {
    width = std::max(width, VariantName(config.value(), v).size());
  }
  auto variant_cell = [&](const std::string& text) {
    return variants ? text + std::string(width + 1 - std::min(width, text.size()), ' ') : std::string();
  };
  std::snprintf(line, sizeof line, "%-7s %-9s %-5s %s%6s %5s %5s %9s %7s %9s %9s %11s %9s\n", "regime", "robot", "trial",
                variant_cell("variant").c_str(), "d0(m)", "runs", "done", "best d", "best cm", "mean d", "successes",
                "evaluations", "cpu h");
  out += line;
  std::int64_t runs = 0, done = 0, evaluations = 0;
  for (const TrialSummary& t : trials.value()) {
    const std::string variant =
        t.variant < config.value().variant_count() ? VariantName(config.value(), t.variant) : std::to_string(t.variant);
    std::snprintf(line, sizeof line, "%-7s %-9s %-5d %s%6.2f %5lld %5lld %9.2f %7lld %9.3f %9lld %11lld %9.3f\n",
                  t.regime < static_cast<int>(regime_names.size()) ? regime_names[t.regime].c_str() : "?",
                  t.morphology.c_str(),
                  t.trial < static_cast<int>(trial_numbers.size()) ? trial_numbers[t.trial] : t.trial + 1,
                  variant_cell(variant).c_str(), t.initial_distance,
                  static_cast<long long>(t.runs), static_cast<long long>(t.done), t.best_distance,
                  static_cast<long long>(std::llround(t.best_distance * 100)), t.mean_distance,
                  static_cast<long long>(t.successes), static_cast<long long>(t.evaluations), t.cpu_seconds / 3600.0);
    out += line;
    runs += t.runs;
    done += t.done;
    evaluations += t.evaluations;
  }
  if (variants) {
    auto fingerprints = store.RecordedVariantFingerprints();
    if (!fingerprints.ok()) return fingerprints.status();
    for (int v = 0; v < config.value().variant_count(); ++v) {
      std::string settings;
      for (const auto& [key, value] : config.value().variants[static_cast<std::size_t>(v)].settings) {
        settings += (settings.empty() ? "" : ", ") + key + " = " + ChoiceValueText(value);
      }
      out += "variant " + VariantName(config.value(), v) + ": " + (settings.empty() ? "the defaults" : settings) +
             (static_cast<std::size_t>(v) < fingerprints.value().size() ? " (model " + fingerprints.value()[v] + ")"
                                                                         : std::string()) +
             "\n";
    }
  }
  std::snprintf(line, sizeof line, "%lld of %lld runs done, %lld evaluations\n", static_cast<long long>(done),
                static_cast<long long>(runs), static_cast<long long>(evaluations));
  out += line;
  auto speculation = store.SpeculationTotals();
  if (!speculation.ok()) return speculation.status();
  const SpeculationStats& s = speculation.value();
  if (s.dispatched > 0) {
    const std::int64_t settled = s.applied + s.wasted;
    std::snprintf(line, sizeof line,
                  "speculation: %lld evaluated ahead, %lld applied, %lld wasted (%.0f%% useful; %lld steps, %.1f CPU s "
                  "wasted)\n",
                  static_cast<long long>(s.dispatched), static_cast<long long>(s.applied),
                  static_cast<long long>(s.wasted), settled > 0 ? 100.0 * s.applied / settled : 0.0,
                  static_cast<long long>(s.wasted_steps), s.wasted_cpu_seconds);
    out += line;
  }
  auto workers = store.WorkerTotals();
  if (!workers.ok()) return workers.status();
  const WorkerSummary& w = workers.value();
  if (w.verified > 0 || w.self_confirmed > 0 || w.rejected > 0 || w.disagreements > 0 || !w.cut_off.empty()) {
    std::snprintf(
        line, sizeof line,
        "workers: %lld seen, %lld results accepted, %lld rejected, %lld disagreement%s, %zu cut off\n"
        "verification: %lld results confirmed by two machines, %lld self-confirmed (one machine), %lld applied "
        "unconfirmed\n",
        static_cast<long long>(w.seen), static_cast<long long>(w.accepted), static_cast<long long>(w.rejected),
        static_cast<long long>(w.disagreements), w.disagreements == 1 ? "" : "s", w.cut_off.size(),
        static_cast<long long>(w.verified), static_cast<long long>(w.self_confirmed),
        static_cast<long long>(w.unconfirmed));
    out += line;
    for (const CutOffWorker& c : w.cut_off) {
      out += "  cut off: " + c.worker_id + " (machine " + MachineOfAddress(c.peer_address) +
             (c.public_key.empty() ? "" : ", key " + c.public_key) + "): " + c.reason +
             (c.unconfirmed_runs.empty() ? "" : "; its unconfirmed results touched runs " + c.unconfirmed_runs) + "\n";
    }
    for (const std::string& a : w.set_aside) out += "  set aside (no decision; the run waits): " + a + "\n";
  }
  auto lifts = store.CutOffLifts();
  if (!lifts.ok()) return lifts.status();
  for (const CutOffLift& l : lifts.value()) {
    out += "  cut-off lifted " + l.at + ": " + l.worker_id + " (machine " + l.machine +
           (l.public_key.empty() ? "" : ", key " + l.public_key) + ")" + (l.note.empty() ? "" : ": " + l.note) + "\n";
  }
  if (w.seen > 0 && w.keyed == 0) {
    out += "identities: unverified (no worker connected with a CURVE key): a worker's id and host are its own word, "
           "and the workers of one address (every loopback worker: this machine) count as one machine "
           "(docs/verification.md)\n";
  }
  auto refusals = store.DoorRefusals();
  if (!refusals.ok()) return refusals.status();
  for (const DoorRefusalRecord& r : refusals.value()) {
    out += "refused at the door (" + std::string(DoorRefusalName(r.reason)) + ", " + std::to_string(r.count) +
           (r.count == 1 ? " time" : " times") + "): " + r.worker_id + " on " + r.host + " (" +
           (r.cpu.empty() ? "CPU not said" : r.cpu) + "): " + r.detail + "\n";
  }
  auto changes = store.CampaignChanges();
  if (!changes.ok()) return changes.status();
  for (const auto& [at, c] : changes.value()) {
    if (IsSettingChange(c)) out += "changed " + at + ": " + c.field + " " + c.old_value + " -> " + c.new_value + "\n";
    else out += "grown " + at + ": " + c.field + " " + c.old_value + " -> " + c.new_value + "\n";
  }
  auto progress = store.LatestProgress();
  if (!progress.ok()) return progress.status();
  if (progress.value() && !progress.value()->waiting.empty()) {
    out += "waiting (the master's last progress record, " + LocalTime(progress.value()->at, "%Y-%m-%d %H:%M:%S") +
           "): " + progress.value()->waiting + "\n";
  }
  return out;
}

}  // namespace chainlab
