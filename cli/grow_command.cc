// `chainlab grow --db FILE [--per-run STEPS] [--runs-per-trial M] [--add-trials D,...] [--config NEW]`: grows an existing
// campaign, finished or not but with no master running on it (campaign/growth.h; docs/config.md,
// "Growing a campaign"), so that it becomes exactly the campaign created with the larger numbers.
// --per-run, --runs-per-trial and --add-trials (initial distances appended after the campaign's own)
// change the stored config; --config gives the whole new config (only those three fields may differ,
// and variants may be added after the campaign's own). Then resume it with `chainlab run --db FILE` or `chainlab master`.
// A damaged database (store/integrity.h) is refused before anything is read from it or written.
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include "campaign/growth.h"
#include "cli/commands.h"
#include "cli/fail.h"
#include "store/campaign.h"
#include "store/campaign_lock.h"
#include "store/integrity.h"
#include "worker/model_description.h"

namespace chainlab {
namespace {

struct GrowOptions {
  std::string db;
  std::optional<double> per_run;
  std::optional<int> runs_per_trial;
  std::vector<double> add_trials;
  std::string config;
};

int Grow(const GrowOptions& o) {
  const bool by_flags = o.per_run || o.runs_per_trial || !o.add_trials.empty();
  if (!by_flags && o.config.empty()) {
    return Fail("grow", "nothing to grow: give --per-run, --runs-per-trial, --add-trials or --config");
  }
  if (!o.config.empty() && by_flags) {
    return Fail("grow", "give --config alone, or --per-run/--runs-per-trial/--add-trials");
  }
  auto lock = CampaignLock::Acquire(o.db);
  if (!lock.ok()) return Fail("grow", lock.status().message());
  // A damaged file first, before its reads fail obscurely (or not at all): refused, nothing written.
  // (No file, or not a database: OpenExistingCampaign says so in its words.)
  auto integrity = QuickCheckFile(o.db);
  if (integrity.ok() && !integrity.value().intact) {
    return Fail("grow", DamagedDatabase(o.db, integrity.value()));
  }
  auto opened = OpenExistingCampaign(o.db);  // read-only: checks it is a campaign before any write
  if (!opened.ok()) return Fail("grow", opened.status());
  // A campaign of another model cannot be resumed by this chainlab: growing it would only migrate it.
  if (Status s = RequireModel(opened.value(), ModelFingerprint(), o.db,
                              "grow and resume it with the chainlab that made it");
      !s.ok()) {
    return Fail("grow", s.message());
  }
  const CampaignConfig current = opened.value().config;
  opened.value().store.reset();
  CampaignConfig grown = current;
  if (!o.config.empty()) {
    auto loaded = LoadCampaignConfig(o.config);
    if (!loaded.ok()) return Fail("grow", loaded.status().message());
    grown = loaded.value();
    grown.scheduler = current.scheduler;  // scheduler settings are not the campaign's to grow
  }
  if (o.per_run) grown.budget_per_run = *o.per_run;
  if (o.runs_per_trial) grown.runs_per_trial = *o.runs_per_trial;
  grown.initial_distances.insert(grown.initial_distances.end(), o.add_trials.begin(), o.add_trials.end());
  auto changes = GrowthChanges(current, grown);
  if (!changes.ok()) return Fail("grow", "database '" + o.db + "': " + changes.status().message());
  auto fingerprints = VariantFingerprints(grown, ModelFingerprint(),
                                          [](const ModelParameters& m) { return ModelFingerprint(m); });
  if (!fingerprints.ok()) return Fail("grow", fingerprints.status().message());
  auto store = Store::Open(o.db);  // migrates an older schema first
  if (!store.ok()) return Fail("grow", store.status());
  if (Status s = store.value()->GrowCampaign(current, grown, changes.value(), fingerprints.value()); !s.ok()) {
    return Fail("grow", s.message());
  }
  for (const ConfigChange& c : changes.value()) {
    std::cout << "grew " << c.field << ": " << c.old_value << " -> " << c.new_value << "\n";
  }
  std::cout << o.db << " now holds " << grown.total_runs() << " runs of " << grown.budget_per_run
            << " steps each; resume it with: chainlab run --db " << o.db << "  (or chainlab master --db " << o.db
            << " ...)\n";
  return 0;
}

}  // namespace

void AddGrowCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<GrowOptions>();
  CLI::App* cmd = app.add_subcommand(
      "grow",
      "Grow an existing campaign (a larger steps budget, more runs per trial, more trials), exactly as if created so");
  cmd->add_option("--db", o->db, "The campaign database (no master may be running on it)")->required();
  cmd->add_option("--per-run", o->per_run, "The new steps budget per run (larger than the campaign's)");
  cmd->add_option("--runs-per-trial", o->runs_per_trial, "The new number of runs per trial (larger)");
  cmd->add_option("--add-trials", o->add_trials,
                  "Initial distances (metres, comma-separated) of trials to append after the campaign's own")
      ->delimiter(',')
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--config", o->config,
                  "The whole new config (a file or preset): only those three fields may differ, and variants be added");
  cmd->callback([o, exit_code] { *exit_code = Grow(*o); });
}

}  // namespace chainlab
