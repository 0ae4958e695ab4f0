#include "campaign/growth.h"

#include <algorithm>
#include <map>
#include <optional>
#include <sstream>

#include <toml++/toml.h>

namespace chainlab {
namespace {

// "section.key" -> value, from the canonical TOML (FormatCampaignConfig), scheduler settings left out.
std::map<std::string, std::string> Fields(const CampaignConfig& config) {
  std::map<std::string, std::string> fields;
  std::istringstream lines(FormatCampaignConfig(config));
  std::string line, section;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    if (line.front() == '[') {
      section = line.rfind("[[", 0) == 0 ? "variants" : line.substr(1, line.find(']') - 1);
      continue;
    }
    const std::size_t eq = line.find(" = ");
    if (eq == std::string::npos || section == "scheduler" || section == "variants") continue;  // (VariantsGrowth)
    fields[section + "." + line.substr(0, eq)] = line.substr(eq + 3);
  }
  return fields;
}

Status Refuse(const std::string& field, const std::string& from, const std::string& to, const std::string& why) {
  return Status::InvalidArgument(field + ": " + from + " -> " + to + ": " + why);
}

std::string VariantNames(const CampaignConfig& config) {
  std::string names;
  for (int v = 0; v < config.variant_count(); ++v) names += (v == 0 ? "" : ", ") + VariantName(config, v);
  return names;
}

// The variants' change, if any: only appended ones (a campaign without variants may name its one as
// a first variant that sets nothing). An error names what else changed.
Result<std::optional<ConfigChange>> VariantsGrowth(const CampaignConfig& current, const CampaignConfig& grown) {
  if (current.variants == grown.variants) return std::optional<ConfigChange>();
  const std::string from = VariantNames(current), to = VariantNames(grown);
  if (current.variants.empty()) {
    if (grown.variants.empty() || !grown.variants.front().settings.empty()) {
      return Refuse("variants", from, to,
                    "the campaign's runs are of the default model: its first variant must set nothing");
    }
  } else {
    const bool prefix = grown.variants.size() >= current.variants.size() &&
                        std::equal(current.variants.begin(), current.variants.end(), grown.variants.begin());
    if (!prefix) {
      return Refuse("variants", from, to,
                    "variants can only be added after the campaign's own, which stay as they are (same names, same "
                    "settings, same order)");
    }
  }
  if (grown.variant_count() <= current.variant_count()) {
    return Refuse("variants", from, to, "no variant added");
  }
  return std::optional<ConfigChange>(ConfigChange{"variants", from, to});
}

// `d` metres as the config's TOML writes it ("1.0").
std::string DistanceText(double d) {
  std::ostringstream out;
  out << toml::value<double>(d);
  return out.str();
}

// Ok when `grown`'s distances are `current`'s followed by at least one more, none of them a distance
// the list already has (a run's draws come from its trial's place: appended trials change no run).
Status TrialsGrowth(const CampaignConfig& current, const CampaignConfig& grown) {
  const std::vector<double>& before = current.initial_distances;
  const std::vector<double>& after = grown.initial_distances;
  if (after.size() <= before.size() || !std::equal(before.begin(), before.end(), after.begin())) {
    return Status::InvalidArgument(
        "trials can only be added after the campaign's own, which stay as they are (same distances, same order): a "
        "run's random draws come from its trial's place in the list");
  }
  for (std::size_t t = before.size(); t < after.size(); ++t) {
    if (std::find(after.begin(), after.begin() + static_cast<std::ptrdiff_t>(t), after[t]) !=
        after.begin() + static_cast<std::ptrdiff_t>(t)) {
      return Status::InvalidArgument("the campaign already has a trial at " + DistanceText(after[t]) + " m");
    }
  }
  return Status::Ok();
}

}  // namespace

Result<std::vector<ConfigChange>> GrowthChanges(const CampaignConfig& current, const CampaignConfig& grown) {
  const auto before = Fields(current), after = Fields(grown);
  std::vector<ConfigChange> changes;
  for (const auto& [field, old_value] : before) {
    auto it = after.find(field);
    const std::string new_value = it == after.end() ? "(none)" : it->second;
    if (new_value == old_value) continue;
    if (field == "budget.per_run") {
      if (current.budget_unit != BudgetUnit::kSteps || grown.budget_unit != BudgetUnit::kSteps) {
        return Refuse(field, old_value, new_value,
                      "only a budget in steps can grow exactly (a CPU-seconds budget depends on the machines)");
      }
      if (!(grown.budget_per_run > current.budget_per_run)) {
        return Refuse(field, old_value, new_value, "a budget can only grow (a smaller one would undo recorded work)");
      }
    } else if (field == "campaign.runs_per_trial") {
      if (grown.runs_per_trial <= current.runs_per_trial) {
        return Refuse(field, old_value, new_value, "runs can only be added (fewer would drop recorded runs)");
      }
    } else if (field == "campaign.initial_distances") {
      if (Status s = TrialsGrowth(current, grown); !s.ok()) return Refuse(field, old_value, new_value, s.message());
    } else {
      return Refuse(field, old_value, new_value,
                    "cannot change in an existing campaign without changing its recorded lineages (only "
                    "budget.per_run in steps, campaign.runs_per_trial and campaign.initial_distances may grow; "
                    "use another --db)");
    }
    changes.push_back({field, old_value, new_value});
  }
  for (const auto& [field, new_value] : after) {
    if (!before.count(field)) return Refuse(field, "(none)", new_value, "cannot be added to an existing campaign");
  }
  auto variants = VariantsGrowth(current, grown);
  if (!variants.ok()) return variants.status();
  if (variants.value()) changes.push_back(*variants.value());
  if (changes.empty()) return Status::InvalidArgument("nothing to grow: the new config equals the campaign's");
  return changes;
}

int GrownRunId(const CampaignConfig& current, const CampaignConfig& grown, int old_id) {
  // (current's trials keep their places in grown: TrialsGrowth)
  const int per_trial = current.runs_per_trial, variants = current.variant_count();
  const int regime = old_id / (per_trial * variants * current.trials());
  const int trial = (old_id / (per_trial * variants)) % current.trials();
  const int variant = (old_id / per_trial) % variants;
  const int index = old_id % per_trial;
  return RunId(grown, regime, trial, variant, index);
}

}  // namespace chainlab
