// The registry of the open choices: every value a campaign's variant may set (docs/config.md,
// "Variants"), in one place: its config key, unit, the range a variant may set, why the paper leaves
// it open, and how it is read from and written into a config. The model's choices (`model.*`: the
// fields of common/model_parameters.h) and the configurable rulings (`rules.*`, `scaffold.*`, which a
// campaign's own [rules] and [scaffold] sections set through the same entries).
//
// What a variant may not set is refused by name (RefusedChoice): what changes the genome's size or
// layout (the runs of two variants would not be paired), Table 1's physical numbers, the step size,
// and the campaign's own settings (its seed, regimes, trials, budget, store and scheduler).
// docs/model.md's table of these choices is checked against this registry (tests/campaign).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "campaign/campaign_config.h"
#include "campaign/choice_value.h"
#include "common/status.h"

namespace chainlab {

struct OpenChoice {
  std::string_view name;   // the config key, e.g. "model.back_sensor_x"
  std::string_view unit;   // "m", "deg", "1/s", "N m", "steps", "" (a number without unit, or a name)
  std::string_view why;    // why the paper leaves it open (one line)
  std::string_view range;  // what a variant may set, as docs/model.md says it, e.g. "-1.5 to 1.5"
  // Sets the choice in `config` from `value`: the problem (without the key) if `value` is of the
  // wrong kind or out of range, and then `config` is unchanged.
  Status (*set)(CampaignConfig& config, const ChoiceValue& value);
  // The choice's value in `config`.
  ChoiceValue (*get)(const CampaignConfig& config);
};

// Every open choice, in the order docs/config.md lists them (and a variant's settings are written).
const std::vector<OpenChoice>& OpenChoices();

// The entry named `name`, or nullptr.
const OpenChoice* FindOpenChoice(std::string_view name);

// Why a variant may not set `name` ("changes the genome's size and layout: ..."), or nullopt if it
// is not refused by name (it may still be unknown: FindOpenChoice).
std::optional<std::string_view> RefusedChoice(std::string_view name);

// Applies one `--set NAME=VALUE` (`chainlab eval`, `chainlab model`) to `config`: only the model's
// choices (model.*) are set so; an error naming the setting and the problem otherwise.
Status ApplyModelSetting(CampaignConfig& config, std::string_view setting);

// Every open choice as a Markdown table (key, unit, default, what a variant may set, why it is
// open): docs/model.md holds it between its "open choices" markers, and a test checks it is this.
std::string OpenChoicesTable();

// Sets `name` to `value` in `config`: an error naming the key and the problem for an unknown key, a
// refused one, a value of the wrong kind or out of range; `config` is unchanged on error.
Status ApplyChoice(CampaignConfig& config, std::string_view name, const ChoiceValue& value);

}  // namespace chainlab
