// The store's part for growing a campaign (store.h, GrowCampaign; campaign/growth.h says what may grow).
#include <string>

#include "common/clock.h"
#include "store/store.h"

namespace chainlab {
namespace {

// Every table with a run_id column, which renumbering rewrites.
constexpr const char* kRunTables[] = {"runs",         "lineage",      "scaffold_events", "successes",
                                      "reevaluations", "evaluations", "disagreements", "unconfirmed_results"};

}  // namespace

Status Store::GrowCampaign(const CampaignConfig& current, const CampaignConfig& grown,
                           const std::vector<ConfigChange>& changes, const std::vector<std::string>& fingerprints) {
  if (buffered() > 0) return Status::FailedPrecondition("grow: the store has uncommitted records");
  {
    Statement unresumable = db_.Prepare(
        "SELECT min(run_id) AS first_run FROM runs WHERE status = 'done' AND resume_status IS NULL");
    if (!unresumable.ok() || !unresumable.Step()) return db_.LastError("reading the runs");
    if (!unresumable.IsNull("first_run") && grown.budget_per_run > current.budget_per_run) {
      return Status::FailedPrecondition("database '" + db_.path() + "': run " +
                                        std::to_string(unresumable.Int("first_run")) +
                                        " finished before schema 4 and kept no phase to continue from: its "
                                        "budget cannot be grown exactly");
    }
  }
  if (Status s = db_.Exec("BEGIN IMMEDIATE"); !s.ok()) return s;
  Status status;
  auto check = [&status](Status s) {
    if (status.ok() && !s.ok()) status = s;
  };
  if (grown.runs_per_trial != current.runs_per_trial || grown.variant_count() != current.variant_count() ||
      grown.trials() != current.trials()) {
    // Old id -> (regime, trial, variant, index) -> new id (GrownRunId), through negative ids so that
    // no step collides with a key still in use.
    const std::string m1 = std::to_string(current.runs_per_trial), m2 = std::to_string(grown.runs_per_trial);
    const std::string v1 = std::to_string(current.variant_count()), v2 = std::to_string(grown.variant_count());
    const std::string t1 = std::to_string(current.trials()), t2 = std::to_string(grown.trials());
    const std::string regime = "(run_id / (" + m1 + " * " + v1 + " * " + t1 + "))";
    const std::string trial = "((run_id / (" + m1 + " * " + v1 + ")) % " + t1 + ")";
    const std::string variant = "((run_id / " + m1 + ") % " + v1 + ")";
    const std::string grown_id = "((" + regime + " * " + t2 + " + " + trial + ") * " + v2 + " + " + variant + ") * " +
                                 m2 + " + run_id % " + m1;
    for (const char* table : kRunTables) {
      check(db_.Exec(std::string("UPDATE ") + table + " SET run_id = -1 - (" + grown_id + ")"));
      check(db_.Exec(std::string("UPDATE ") + table + " SET run_id = -1 - run_id"));
    }
    check(db_.Exec(std::string("UPDATE workers SET ") + UnconfirmedRunsSet() + " WHERE unconfirmed_runs IS NOT NULL"));
    for (int old_id = 0, next = 0; status.ok() && next < grown.total_runs(); ++next) {
      if (old_id < current.total_runs() && GrownRunId(current, grown, old_id) == next) {
        ++old_id;
        continue;
      }
      RecordRunState(InitialRunState(grown, next));
    }
    if (status.ok()) check(WriteBuffer());
    ClearBuffer();
  }
  if (grown.budget_per_run > current.budget_per_run) {
    Statement reopen = db_.Prepare(
        "UPDATE runs SET status = resume_status, resume_status = NULL WHERE status = 'done' AND "
        "resume_status IS NOT NULL AND steps_spent < :budget");
    reopen.Bind(":budget", grown.budget_per_run);
    check(reopen.Run());
  }
  Statement campaign = db_.Prepare(
      "UPDATE campaign SET config_toml = :config_toml, budget_per_run = :budget_per_run, total_runs = :total_runs "
      "WHERE id = 1");
  campaign.Bind(":config_toml", FormatCampaignConfig(grown))
      .Bind(":budget_per_run", grown.budget_per_run)
      .Bind(":total_runs", grown.total_runs());
  check(campaign.Run());
  if (grown.variants != current.variants) {  // the variants rows again (names and fingerprints)
    check(db_.Exec("DELETE FROM variants"));
    check(WriteVariants(grown, fingerprints, 0));
  }
  Statement change = db_.Prepare(InsertSql("campaign_changes", {"at", "field", "old_value", "new_value"}));
  const std::string at = IsoUtcNow();
  for (const ConfigChange& c : changes) {
    change.Bind(":at", at).Bind(":field", c.field).Bind(":old_value", c.old_value).Bind(":new_value", c.new_value);
    check(change.Run());
  }
  if (status.ok()) status = db_.Exec("COMMIT");
  if (!status.ok()) db_.Exec("ROLLBACK");
  return status;
}

Result<std::vector<std::pair<std::string, ConfigChange>>> Store::CampaignChanges() {
  if (schema_version_ < 4) return std::vector<std::pair<std::string, ConfigChange>>();
  return ReadCampaignChanges(db_);
}

Status Store::RecordSettingChange(const ConfigChange& c) {
  Statement change = db_.Prepare(InsertSql("campaign_changes", {"at", "field", "old_value", "new_value"}));
  change.Bind(":at", IsoUtcNow()).Bind(":field", c.field).Bind(":old_value", c.old_value).Bind(":new_value", c.new_value);
  return change.Run();
}

Result<std::vector<std::pair<std::string, ConfigChange>>> ReadCampaignChanges(Database& db) {
  std::vector<std::pair<std::string, ConfigChange>> out;
  Statement q = db.Prepare("SELECT at, field, old_value, new_value FROM campaign_changes ORDER BY id");
  if (!q.ok()) return q.error();
  while (q.Step()) {
    out.push_back({q.Text("at"), ConfigChange{q.Text("field"), q.Text("old_value"), q.Text("new_value")}});
  }
  if (!q.error().ok()) return q.error();
  return out;
}

}  // namespace chainlab
