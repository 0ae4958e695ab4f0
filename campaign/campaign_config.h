// A campaign's configuration: which runs exist (regimes x initial distances x runs per trial), their
// budget, the seed, every configurable ruling and the scaffold constants. Read from TOML
// (docs/config.md lists every key); the presets `demo`, `trials` and `paper` ship in campaign/presets/.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "campaign/choice_value.h"
#include "campaign/verify_policy.h"
#include "common/model_parameters.h"
#include "common/evaluation.h"
#include "common/morphology.h"
#include "common/status.h"

namespace chainlab {

enum class BudgetUnit { kSteps, kCpuSeconds };
std::string_view BudgetUnitName(BudgetUnit unit);  // "steps", "cpu_seconds"

struct ScaffoldConstants {
  int initial_steps = 100;        // evaluation time of a run's first evaluation
  double harden_distance = 0.01;  // m added to the target distance on each success
  int ease_steps = 10;            // steps added to the evaluation time on each failure
  int failure_generations = 100;  // generations without success or easing that make a failure
};

// How the master schedules a campaign's evaluations. None of it changes a lineage with honest
// workers (docs/speculation.md, docs/verification.md), so a campaign may be resumed with other
// settings (`--speculation`, `--verify`).
inline constexpr int kSpeculationAuto = 0;  // spare slots shared among the runs not done
inline constexpr int kMaxSpeculation = 64;  // evaluations in flight per run, at most
inline constexpr double kDefaultVerifySample = 0.02;  // scheduler.verify_sample
struct SchedulerSettings {
  int speculation = kSpeculationAuto;            // evaluations in flight per run: 1 (none), K, or kSpeculationAuto
  VerifyPolicy verify = VerifyPolicy::kAdopted;  // docs/verification.md
  // The share of the results `verify` would apply unconfirmed that are confirmed anyway, picked by
  // the master's seeded stream (spot checks, docs/verification.md); in [0, 1].
  double verify_sample = kDefaultVerifySample;
  // How many machines confirm a result that changes a lineage: 1, 2 or kConfirmMachinesAuto
  // (campaign/verify_policy.h).
  int confirm_machines = kConfirmMachinesAuto;
  bool operator==(const SchedulerSettings&) const = default;
};

// A variant (docs/config.md, "Variants"): a name and the open choices it sets
// (campaign/open_choices.h), in the registry's order; every other choice is the campaign's.
struct Variant {
  std::string name;
  std::vector<std::pair<std::string, ChoiceValue>> settings;
  bool operator==(const Variant&) const = default;
};
// The name of a campaign's one variant when it lists none.
inline constexpr const char* kDefaultVariantName = "default";

struct CampaignConfig {
  std::string name;
  std::uint64_t seed = 0;
  std::vector<Morphology> regimes;        // regime I, II, ...
  std::vector<double> initial_distances;  // trial 1, 2, ...: the target distance a run starts at
  int runs_per_trial = 1;
  BudgetUnit budget_unit = BudgetUnit::kSteps;
  double budget_per_run = 0;  // simulated steps, or CPU seconds
  EvaluationRules rules;      // layout, integrator, touch, gene ranges
  double bias_range = 1.0;    // theta in [-bias_range, bias_range]
  double expected_replacements = 10.0;
  ScaffoldConstants scaffold;
  bool record_evaluations = false;  // one row per evaluation (large)
  int checkpoint_every = 64;        // lineage rows between full-genome checkpoints
  SchedulerSettings scheduler;
  // The model's open choices (common/model_parameters.h): the defaults, but in a variant's config
  // (VariantConfig), which sets them.
  ModelParameters model;
  // The variants ([[variants]]); empty: one, "default", that sets nothing (today's campaign).
  std::vector<Variant> variants;

  int trials() const { return static_cast<int>(initial_distances.size()); }
  int variant_count() const { return variants.empty() ? 1 : static_cast<int>(variants.size()); }
  // Runs are numbered regime x trial x variant x index: run id ((regime T + trial) V + variant) R +
  // index (RunId), so that a campaign without variants numbers them as it always did.
  int total_runs() const { return static_cast<int>(regimes.size()) * trials() * variant_count() * runs_per_trial; }
};

// The id of the run at (regime, trial, variant, index) of `config` (the numbering above).
inline int RunId(const CampaignConfig& config, int regime, int trial, int variant, int index) {
  return ((regime * config.trials() + trial) * config.variant_count() + variant) * config.runs_per_trial + index;
}

// The config variant `v` of `config` runs under: `config` with the variant's settings applied (its
// model, rules and scaffold). The same config for a campaign without variants. REQUIRES: config was
// parsed (its settings are valid), 0 <= v < variant_count().
CampaignConfig VariantConfig(const CampaignConfig& config, int v);
// The variant's name: "default" for a campaign without variants.
std::string VariantName(const CampaignConfig& config, int v);

// Parses and validates TOML text. `source` names the text in errors (a path or "preset demo").
// Every error names the key and the problem, e.g. "demo.toml: budget.per_run: must be > 0".
// Unknown keys are errors too (a misspelt key must not be silently ignored).
Result<CampaignConfig> ParseCampaignConfig(std::string_view toml_text, std::string_view source);

// "demo" or "paper" load a shipped preset; anything else is read as a file path.
Result<CampaignConfig> LoadCampaignConfig(const std::string& preset_or_path);

// The preset's TOML text, or an empty string if there is no such preset.
std::string_view PresetText(std::string_view name);

// A canonical TOML rendering of the config, stored in the database; parsing it gives back an
// equal config. [scheduler] appears only when it differs from the defaults.
std::string FormatCampaignConfig(const CampaignConfig& config);

// The trials' numbers as the paper names them when every initial distance is one of its seven
// (trial k at d = 0.5 (k - 1) m, so d = 1.0 m is trial 3), else 1, 2, ... in config order. The
// report (analysis/campaign_db.py trial_numbers) and the dashboard (/api/campaign trial_numbers)
// name trials by it.
std::vector<int> TrialNumbers(const CampaignConfig& config);

// The trials (0-based positions in initial_distances) by initial distance, nearest first, ties by
// position: the order in which `chainlab status`, the dashboard and the report (analysis/
// campaign_db.py trial_order) list them, whatever the config's order (a grown campaign's appended
// trials may lie between its own: [0.0, 3.0, 1.0, 2.0] is listed 0.0, 1.0, 2.0, 3.0). A trial's
// position, not this order, places its runs and seeds (docs/config.md, "Seeding").
std::vector<int> TrialOrder(const CampaignConfig& config);

// The regimes' names as the paper names them when each regime is a robot of its own (regime I the
// quadruped, regime II the hexapod, in whatever order the campaign lists them), else "1", "2", ... in
// config order (a robot listed twice has no paper name). `chainlab status`, the dashboard
// (/api/campaign regime_names) and the report (analysis/campaign_db.py regime_names) name regimes by it.
std::vector<std::string> RegimeNames(const CampaignConfig& config);

// True if the two configs describe the same campaign: equal but for their scheduler settings.
bool SameCampaign(const CampaignConfig& a, const CampaignConfig& b);

}  // namespace chainlab
