#include "campaign/open_choices.h"

#include <cmath>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <sstream>

#include <toml++/toml.h>

#include "common/compiler_warnings.h"

namespace chainlab {
namespace {

// The problem with a number outside [lo, hi], or nullopt.
std::optional<std::string> OutsideRange(double v, double lo, double hi, std::string_view what) {
  if (std::isfinite(v) && v >= lo && v <= hi) return std::nullopt;
  char text[160];
  std::snprintf(text, sizeof text, "must be %s from %g to %g", std::string(what).c_str(), lo, hi);
  return std::string(text);
}

// A real-valued choice in [lo, hi] stored in `field` of the config (a member pointer chain).
template <auto Field>
Status SetReal(CampaignConfig& c, const ChoiceValue& value, double lo, double hi) {
  const std::optional<double> v = AsNumber(value);
  if (!v) return Status::InvalidArgument("must be a number");
  if (auto problem = OutsideRange(*v, lo, hi, "a number")) return Status::InvalidArgument(*problem);
  c.model.*Field = *v;
  return Status::Ok();
}

// The range text, the setter and the getter of a real-valued model choice in [lo, hi] (one source
// for the bounds: the text is made from them).
#define CHAINLAB_REAL_CHOICE(field, lo, hi)                                                                      \
  #lo " to " #hi, [](CampaignConfig& c, const ChoiceValue& v) { return SetReal<&ModelParameters::field>(c, v, lo, hi); }, \
      [](const CampaignConfig& c) { return ChoiceValue(c.model.field); }

// An integer choice in [lo, hi] (an integer, not a number with a fraction).
Status IntegerIn(const ChoiceValue& value, std::int64_t lo, std::int64_t hi, int* out) {
  const std::int64_t* v = std::get_if<std::int64_t>(&value);
  if (v == nullptr) return Status::InvalidArgument("must be an integer");
  if (*v < lo || *v > hi) {
    return Status::InvalidArgument("must be between " + std::to_string(lo) + " and " + std::to_string(hi));
  }
  *out = static_cast<int>(*v);
  return Status::Ok();
}

const std::string* StringOf(const ChoiceValue& value) { return std::get_if<std::string>(&value); }

const std::vector<OpenChoice> kChoices = {
    // ---- The model (common/model_parameters.h; docs/model.md, "Choices beyond the rulings") ----
    {"model.back_sensor_x", "m",
     "Table 1 places no sensor on the back: ours sits on the top face's centre line, this far ahead of the centre",
     CHAINLAB_REAL_CHOICE(back_sensor_x, -1.5, 1.5)},
    {"model.claw_base_x", "m",
     "the paper gives no mount for the claw: its base's centre this far ahead of the body's centre (the d = 0 "
     "target moves with it)",
     CHAINLAB_REAL_CHOICE(claw_base_x, 1.5, 2.0)},
    {"model.claw_base_z", "m",
     "the paper gives no mount for the claw: its base's centre this far above (negative: below) the body's "
     "centre; it sets the height at which the pincers meet the target",
     CHAINLAB_REAL_CHOICE(claw_base_z, -0.8, 0.3)},
    {"model.arm_open_degrees", "deg",
     "Table 1 gives the arms' range (-45 to 0 deg), not where 0 points: each arm's rest direction, outward "
     "from straight ahead",
     CHAINLAB_REAL_CHOICE(arm_open_degrees, 0.0, 60.0)},
    {"model.claw_friction", "", "the paper gives no frictions: Coulomb mu of the claw's arms and tips on "
                                           "the target",
     CHAINLAB_REAL_CHOICE(claw_friction, 0.0, 10.0)},
    {"model.claw_rolling_friction", "",
     "the paper gives no frictions: rolling friction (rho) of the claw's arms and tips on the target",
     CHAINLAB_REAL_CHOICE(claw_rolling_friction, 0.0, 10.0)},
    {"model.ground_friction", "",
     "the paper gives no frictions: Coulomb mu of the robot and the target on the ground",
     CHAINLAB_REAL_CHOICE(ground_friction, 0.1, 10.0)},
    {"model.servo_gain", "1/s",
     "the paper names no servo: the original code's proportional gain (rulings.md)",
     CHAINLAB_REAL_CHOICE(servo_gain, 0.5, 50.0)},
    {"model.strong_max_force", "N m",
     "the paper names no motor strength: the legs' and claw base's maximum torque (the original code's)",
     CHAINLAB_REAL_CHOICE(strong_max_force, 10.0, 2000.0)},
    {"model.claw_max_force", "N m",
     "the paper names no motor strength: the claw arms' and tips' maximum torque (the original code's)",
     CHAINLAB_REAL_CHOICE(claw_max_force, 1.0, 1000.0)},
    {"model.still_linear_speed", "m/s",
     "\"ceased to move\" has no threshold in the paper: early stop when every body is slower than this",
     CHAINLAB_REAL_CHOICE(still_linear_speed, 0.0, 1.0)},
    {"model.still_angular_speed", "rad/s",
     "\"ceased to move\": and every body turns slower than this",
     CHAINLAB_REAL_CHOICE(still_angular_speed, 0.0, 10.0)},
    {"model.still_target_change", "rad",
     "\"ceased to move\": and every commanded angle changes less than this per step",
     CHAINLAB_REAL_CHOICE(still_target_change, 0.0, 0.1)},
    {"model.still_window_steps", "steps",
     "\"ceased to move\": for this many consecutive steps before a success", "1 to 100000",
     [](CampaignConfig& c, const ChoiceValue& v) {
       return IntegerIn(v, 1, 100000, &c.model.still_window_steps);
     },
     [](const CampaignConfig& c) { return ChoiceValue(std::int64_t{c.model.still_window_steps}); }},
    {"model.fitness_form", "",
     "eqn 3 as printed scores 1 + the maximum D_back over the evaluation once both tips touched at some step; the "
     "original code (rulings.md, the default) scores 1 + D_back only on steps where both tips touch", "\"per_step\" or \"eqn3\"",
     [](CampaignConfig& c, const ChoiceValue& v) {
       const std::string* name = StringOf(v);
       if (name == nullptr) return Status::InvalidArgument("must be \"per_step\" or \"eqn3\"");
       auto form = ParseFitnessForm(*name);
       if (!form.ok()) return form.status();
       c.model.fitness_form = form.value();
       return Status::Ok();
     },
     [](const CampaignConfig& c) { return ChoiceValue(std::string(FitnessFormName(c.model.fitness_form))); }},

    // ---- The configurable rulings (rulings.md; docs/config.md) ----
    {"rules.integrator", "", "the paper does not say how the CTRNN is integrated", "\"rk4\" or \"euler\"",
     [](CampaignConfig& c, const ChoiceValue& v) {
       const std::string* name = StringOf(v);
       if (name == nullptr) return Status::InvalidArgument("must be a string");
       auto i = ParseIntegrator(*name);
       if (!i.ok()) return i.status();
       c.rules.integrator = i.value();
       return Status::Ok();
     },
     [](const CampaignConfig& c) { return ChoiceValue(std::string(IntegratorName(c.rules.integrator))); }},
    {"rules.touch", "", "the paper does not say what a claw tip's touch sensor responds to", "\"target\" or \"any\"",
     [](CampaignConfig& c, const ChoiceValue& v) {
       const std::string* name = StringOf(v);
       if (name == nullptr) return Status::InvalidArgument("must be a string");
       auto t = ParseTouchRule(*name);
       if (!t.ok()) return Status::InvalidArgument("must be \"target\" or \"any\", not \"" + *name + "\"");
       c.rules.touch = t.value();
       return Status::Ok();
     },
     [](const CampaignConfig& c) { return ChoiceValue(std::string(TouchRuleName(c.rules.touch))); }},
    {"rules.bias_range", "", "the paper's bias range [-1, 1] and the original code's [-4, 4] differ", "above 0, up to 100",
     [](CampaignConfig& c, const ChoiceValue& v) {
       const std::optional<double> bias = AsNumber(v);
       if (!bias) return Status::InvalidArgument("must be a number");
       if (!std::isfinite(*bias) || *bias <= 0 || *bias > 100) return Status::InvalidArgument("must be in (0, 100]");
       c.bias_range = *bias;
       c.rules.ranges.bias = {-*bias, *bias};
       return Status::Ok();
     },
     [](const CampaignConfig& c) { return ChoiceValue(c.bias_range); }},
    {"rules.expected_replacements", "genes",
     "the paper's mutation replaces each gene with probability 10 / genome size", "above 0, up to the genome size",
     [](CampaignConfig& c, const ChoiceValue& v) {
       const std::optional<double> n = AsNumber(v);
       if (!n) return Status::InvalidArgument("must be a number");
       c.expected_replacements = *n;  // (its upper bound depends on the regimes: checked with them)
       return Status::Ok();
     },
     [](const CampaignConfig& c) { return ChoiceValue(c.expected_replacements); }},
    {"scaffold.initial_steps", "steps", "a run's first evaluation time", "1 to 10000000",
     [](CampaignConfig& c, const ChoiceValue& v) { return IntegerIn(v, 1, 10000000, &c.scaffold.initial_steps); },
     [](const CampaignConfig& c) { return ChoiceValue(std::int64_t{c.scaffold.initial_steps}); }},
    {"scaffold.harden_distance", "m", "how far the target moves on each success", "above 0, up to 10",
     [](CampaignConfig& c, const ChoiceValue& v) {
       const std::optional<double> d = AsNumber(v);
       if (!d) return Status::InvalidArgument("must be a number");
       if (!std::isfinite(*d) || *d <= 0 || *d > 10) return Status::InvalidArgument("must be in (0, 10] metres");
       c.scaffold.harden_distance = *d;
       return Status::Ok();
     },
     [](const CampaignConfig& c) { return ChoiceValue(c.scaffold.harden_distance); }},
    {"scaffold.ease_steps", "steps",
     "the steps added on each failure: the text's 10 against the pseudocode's 100 (rulings.md)", "0 to 1000000",
     [](CampaignConfig& c, const ChoiceValue& v) { return IntegerIn(v, 0, 1000000, &c.scaffold.ease_steps); },
     [](const CampaignConfig& c) { return ChoiceValue(std::int64_t{c.scaffold.ease_steps}); }},
    {"scaffold.failure_generations", "generations",
     "generations without a success or easing that make a failure (the paper's 100)", "1 to 100000000",
     [](CampaignConfig& c, const ChoiceValue& v) {
       return IntegerIn(v, 1, 100000000, &c.scaffold.failure_generations);
     },
     [](const CampaignConfig& c) { return ChoiceValue(std::int64_t{c.scaffold.failure_generations}); }},
};

#undef CHAINLAB_REAL_CHOICE

struct Refusal {
  std::string_view prefix;  // a key, or a section ending in '.'
  std::string_view why;
};
const std::vector<Refusal> kRefused = {
    {"rules.layout", "changes the genome's size and layout: the variants' runs would not draw the same genomes"},
    {"model.time_step", "the paper's step size (0.005 s) is not an open choice"},
    {"model.target_size", "Table 1's physical numbers are the paper's, not open choices"},
    {"model.target_mass", "Table 1's physical numbers are the paper's, not open choices"},
    {"model.body_size", "Table 1's physical numbers are the paper's, not open choices"},
    {"model.body_mass", "Table 1's physical numbers are the paper's, not open choices"},
    {"model.leg_length", "Table 1's physical numbers are the paper's, not open choices"},
    {"model.leg_radius", "Table 1's physical numbers are the paper's, not open choices"},
    {"model.leg_mass", "Table 1's physical numbers are the paper's, not open choices"},
    {"model.claw_part_length", "Table 1's physical numbers are the paper's, not open choices"},
    {"model.claw_part_mass", "Table 1's physical numbers are the paper's, not open choices"},
    {"model.joint_limits", "Table 1's physical numbers are the paper's, not open choices"},
    {"campaign.", "the campaign's own setting, the same for every variant"},
    {"budget.", "the campaign's own setting, the same for every variant (the arms must be paired)"},
    {"store.", "the campaign's own setting, the same for every variant"},
    {"scheduler.", "the campaign's own setting, the same for every variant"},
};

}  // namespace

const std::vector<OpenChoice>& OpenChoices() { return kChoices; }

const OpenChoice* FindOpenChoice(std::string_view name) {
  for (const OpenChoice& c : kChoices) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

std::optional<std::string_view> RefusedChoice(std::string_view name) {
  for (const Refusal& r : kRefused) {
    const bool section = r.prefix.back() == '.';
    if (section ? name.substr(0, r.prefix.size()) == r.prefix : name == r.prefix) return r.why;
  }
  return std::nullopt;
}

Status ApplyChoice(CampaignConfig& config, std::string_view name, const ChoiceValue& value) {
  const std::string key(name);
  if (auto why = RefusedChoice(name)) return Status::InvalidArgument(key + ": a variant may not set it: " + std::string(*why));
  const OpenChoice* choice = FindOpenChoice(name);
  if (choice == nullptr) return Status::InvalidArgument(key + ": unknown key (not an open choice: docs/config.md lists them)");
  CampaignConfig changed = config;
  if (Status s = choice->set(changed, value); !s.ok()) return Status::InvalidArgument(key + ": " + s.message());
  config = std::move(changed);
  return Status::Ok();
}

Status ApplyModelSetting(CampaignConfig& config, std::string_view setting) {
  const std::string text(setting);
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) return Status::InvalidArgument("--set " + text + ": expected NAME=VALUE");
  const std::string name = text.substr(0, eq);
  if (name.rfind("model.", 0) != 0) {
    return Status::InvalidArgument("--set " + name + ": only the model's choices (model.*) are set so; the rules "
                                   "have flags of their own (chainlab eval --integrator, --touch, --wide-bias)");
  }
  auto value = ParseChoiceValue(text.substr(eq + 1));
  if (!value.ok()) return Status::InvalidArgument("--set " + name + ": " + value.status().message());
  if (Status s = ApplyChoice(config, name, value.value()); !s.ok()) return Status::InvalidArgument("--set " + s.message());
  return Status::Ok();
}

std::string OpenChoicesTable() {
  const CampaignConfig defaults;
  std::string out = "| key | unit | default | a variant may set | why it is open |\n|---|---|---|---|---|\n";
  for (const OpenChoice& c : kChoices) {
    out += "| `" + std::string(c.name) + "` | " + (c.unit.empty() ? "" : std::string(c.unit)) + " | " +
           ChoiceValueText(c.get(defaults)) + " | " + std::string(c.range) + " | " + std::string(c.why) + " |\n";
  }
  return out;
}

std::string ChoiceValueText(const ChoiceValue& value) {
  if (const double* d = std::get_if<double>(&value)) {
    char text[64];
    const auto end = std::to_chars(text, text + sizeof text, *d).ptr;  // the shortest text that reads back
    std::string out(text, end);
    if (out.find_first_of(".eEn") == std::string::npos) out += ".0";  // a number, not an integer
    return out;
  }
  if (const std::int64_t* i = std::get_if<std::int64_t>(&value)) return std::to_string(*i);
  if (const bool* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  return "\"" + std::get<std::string>(value) + "\"";
}

// GCC 12's false -Wrestrict on a one-character literal joined to a string (common/compiler_warnings.h).
CHAINLAB_GCC12_FALSE_WRESTRICT_BEGIN
Result<ChoiceValue> ParseChoiceValue(std::string_view text) {
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + std::string(text));
  } catch (const toml::parse_error&) {
    // A bare word: a name (--set model.fitness_form=eqn3).
    bool word = !text.empty();
    for (char ch : text) word = word && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-');
    if (word) return ChoiceValue(std::string(text));
    return Status::InvalidArgument("'" + std::string(text) + "' is not a value (a number, an integer, true, false or a name)");
  }
  const toml::node* v = parsed.get("v");
  if (v->is_integer()) return ChoiceValue(*v->value<std::int64_t>());
  if (v->is_floating_point()) return ChoiceValue(*v->value<double>());
  if (v->is_boolean()) return ChoiceValue(*v->value<bool>());
  if (v->is_string()) return ChoiceValue(*v->value<std::string>());
  return Status::InvalidArgument("'" + std::string(text) + "' is not a value (a number, an integer, true, false or a name)");
}
CHAINLAB_GCC12_FALSE_WRESTRICT_END

}  // namespace chainlab
