#include "campaign/campaign_config.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "campaign/open_choices.h"
#include "campaign/presets.h"

namespace chainlab {
namespace {

// Walks the TOML document, converting and checking one key at a time; the first problem wins.
class Reader {
 public:
  Reader(const toml::table& root, std::string source) : root_(root), source_(std::move(source)) {}

  const Status& status() const { return status_; }
  bool ok() const { return status_.ok(); }

  void Fail(const std::string& key, const std::string& problem) {
    if (status_.ok()) status_ = Status::InvalidArgument(source_ + ": " + key + ": " + problem);
  }

  // Refuses sections and keys that are not in `known` ("section" or "section.key").
  void CheckKnownKeys(const std::set<std::string>& known) {
    for (const auto& [section, node] : root_) {
      const std::string s(section.str());
      if (s == "variants") continue;  // an array of tables: ParseVariants
      if (!known.count(s)) {
        Fail(s, "unknown section");
        return;
      }
      const toml::table* table = node.as_table();
      if (table == nullptr) {
        Fail(s, "must be a table ([" + s + "])");
        return;
      }
      for (const auto& [key, value] : *table) {
        const std::string k = s + "." + std::string(key.str());
        if (!known.count(k)) {
          Fail(k, "unknown key");
          return;
        }
      }
    }
  }

  template <typename T>
  std::optional<T> Get(const std::string& section, const std::string& key, bool required) {
    const std::string name = section + "." + key;
    const toml::node* node = root_.at_path(name).node();
    if (node == nullptr) {
      if (required) Fail(name, "missing");
      return std::nullopt;
    }
    if constexpr (std::is_same_v<T, double>) {
      if (auto v = node->value<double>()) return *v;  // integers convert too
      Fail(name, "must be a number");
    } else if constexpr (std::is_same_v<T, std::int64_t>) {
      if (node->is_integer()) return node->value<std::int64_t>();
      Fail(name, "must be an integer");
    } else if constexpr (std::is_same_v<T, bool>) {
      if (node->is_boolean()) return node->value<bool>();
      Fail(name, "must be true or false");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (node->is_string()) return node->value<std::string>();
      Fail(name, "must be a string");
    }
    return std::nullopt;
  }

  const toml::array* GetArray(const std::string& name) {
    const toml::node* node = root_.at_path(name).node();
    if (node == nullptr) {
      Fail(name, "missing");
      return nullptr;
    }
    if (!node->is_array()) {
      Fail(name, "must be an array");
      return nullptr;
    }
    return node->as_array();
  }

 private:
  const toml::table& root_;
  std::string source_;
  Status status_;
};

// A TOML value as an open choice's value; nullopt for a table, an array or a date.
std::optional<ChoiceValue> ToChoiceValue(const toml::node& node) {
  if (node.is_integer()) return ChoiceValue(*node.value<std::int64_t>());
  if (node.is_floating_point()) return ChoiceValue(*node.value<double>());
  if (node.is_string()) return ChoiceValue(*node.value<std::string>());
  if (node.is_boolean()) return ChoiceValue(*node.value<bool>());
  return std::nullopt;
}

// The keys of `table` as dotted names ("model.back_sensor_x" whether written so, quoted, or as a
// [variants.model] table), with their nodes.
void Flatten(const toml::table& table, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [key, node] : table) {
    const std::string name = prefix + std::string(key.str());
    if (const toml::table* inner = node.as_table()) Flatten(*inner, name + ".", out);
    else out.push_back({name, &node});
  }
}

bool IsVariantName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char ch : name) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-' && ch != '.') return false;
  }
  return true;
}

// [[variants]]: each a name and the open choices it sets, checked against `base` (whose own
// settings it starts from). Errors name the variant and the key.
Status ParseVariants(const toml::node& node, CampaignConfig& base, std::string_view source) {
  const std::string where(source);
  const toml::array* list = node.as_array();
  if (list == nullptr || list->empty()) {
    return Status::InvalidArgument(where + ": variants: must be a list of [[variants]] tables, at least one");
  }
  std::set<std::string> names;
  std::vector<Variant> variants;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const toml::table* table = (*list)[i].as_table();
    const std::string which = "variants[" + std::to_string(i + 1) + "]";
    if (table == nullptr) return Status::InvalidArgument(where + ": " + which + ": must be a table ([[variants]])");
    Variant v;
    if (const toml::node* name = table->get("name"); name != nullptr && name->is_string()) v.name = *name->value<std::string>();
    if (!IsVariantName(v.name)) {
      return Status::InvalidArgument(where + ": " + which + ".name: must be a name of letters, digits, '_', '-' and '.' "
                                     "(at most 64), not '" + v.name + "'");
    }
    if (!names.insert(v.name).second) {
      return Status::InvalidArgument(where + ": " + which + ": variant name '" + v.name + "' is used twice");
    }
    std::vector<std::pair<std::string, const toml::node*>> keys;
    Flatten(*table, "", keys);
    CampaignConfig scratch = base;
    for (const auto& [key, value_node] : keys) {
      if (key == "name") continue;
      const std::string prefix = where + ": variant '" + v.name + "': ";
      auto value = ToChoiceValue(*value_node);
      if (!value) return Status::InvalidArgument(prefix + key + ": must be a number, a string or true/false");
      if (Status s = ApplyChoice(scratch, key, *value); !s.ok()) return Status::InvalidArgument(prefix + s.message());
      v.settings.push_back({key, *value});
    }
    // In the registry's order: one canonical text for one variant, however it was written.
    std::vector<std::pair<std::string, ChoiceValue>> ordered;
    for (const OpenChoice& choice : OpenChoices()) {
      for (const auto& setting : v.settings) {
        if (setting.first == choice.name) ordered.push_back(setting);
      }
    }
    v.settings = std::move(ordered);
    variants.push_back(std::move(v));
  }
  base.variants = std::move(variants);
  return Status::Ok();
}

const std::set<std::string> kKnownKeys = {"campaign",
                                          "campaign.name",
                                          "campaign.seed",
                                          "campaign.regimes",
                                          "campaign.initial_distances",
                                          "campaign.runs_per_trial",
                                          "budget",
                                          "budget.unit",
                                          "budget.per_run",
                                          "rules",
                                          "rules.layout",
                                          "rules.integrator",
                                          "rules.touch",
                                          "rules.bias_range",
                                          "rules.expected_replacements",
                                          "scaffold",
                                          "scaffold.initial_steps",
                                          "scaffold.harden_distance",
                                          "scaffold.ease_steps",
                                          "scaffold.failure_generations",
                                          "store",
                                          "store.record_evaluations",
                                          "store.checkpoint_every",
                                          "scheduler",
                                          "scheduler.speculation",
                                          "scheduler.verify",
                                          "scheduler.verify_sample",
                                          "scheduler.confirm_machines"};

}  // namespace

std::string_view BudgetUnitName(BudgetUnit unit) { return unit == BudgetUnit::kSteps ? "steps" : "cpu_seconds"; }

Result<CampaignConfig> ParseCampaignConfig(std::string_view toml_text, std::string_view source) {
  toml::table root;
  try {
    root = toml::parse(toml_text, std::string_view(source));
  } catch (const toml::parse_error& error) {
    const auto& where = error.source().begin;
    return Status::InvalidArgument(std::string(source) + ":" + std::to_string(where.line) + ":" +
                                   std::to_string(where.column) + ": " + std::string(error.description()));
  }
  Reader r(root, std::string(source));
  r.CheckKnownKeys(kKnownKeys);
  if (!r.ok()) return r.status();

  CampaignConfig c;
  c.name = r.Get<std::string>("campaign", "name", true).value_or("");
  if (r.ok() && c.name.empty()) r.Fail("campaign.name", "must not be empty");
  if (auto seed = r.Get<std::int64_t>("campaign", "seed", true); seed) {
    if (*seed < 0) r.Fail("campaign.seed", "must be >= 0");
    c.seed = static_cast<std::uint64_t>(*seed);
  }
  if (const toml::array* regimes = r.GetArray("campaign.regimes")) {
    if (regimes->empty()) r.Fail("campaign.regimes", "must list at least one morphology");
    for (const toml::node& n : *regimes) {
      auto name = n.value<std::string>();
      if (!name) {
        r.Fail("campaign.regimes", "must be strings");
        break;
      }
      auto m = ParseMorphology(*name);
      if (!m.ok()) {
        r.Fail("campaign.regimes", m.status().message());
        break;
      }
      c.regimes.push_back(m.value());
    }
  }
  if (const toml::array* distances = r.GetArray("campaign.initial_distances")) {
    if (distances->empty()) r.Fail("campaign.initial_distances", "must list at least one distance");
    for (const toml::node& n : *distances) {
      auto d = n.value<double>();
      if (!d || !std::isfinite(*d) || *d < 0) {
        r.Fail("campaign.initial_distances", "must be numbers >= 0 (metres)");
        break;
      }
      c.initial_distances.push_back(*d);
    }
  }
  if (auto runs = r.Get<std::int64_t>("campaign", "runs_per_trial", true); runs) {
    if (*runs < 1 || *runs > 1000000) r.Fail("campaign.runs_per_trial", "must be between 1 and 1000000");
    c.runs_per_trial = static_cast<int>(*runs);
  }
  if (auto unit = r.Get<std::string>("budget", "unit", true); unit) {
    if (*unit == "steps") c.budget_unit = BudgetUnit::kSteps;
    else if (*unit == "cpu_seconds") c.budget_unit = BudgetUnit::kCpuSeconds;
    else r.Fail("budget.unit", "must be \"steps\" or \"cpu_seconds\", not \"" + *unit + "\"");
  }
  if (auto budget = r.Get<double>("budget", "per_run", true); budget) {
    if (!std::isfinite(*budget) || *budget <= 0) r.Fail("budget.per_run", "must be > 0");
    c.budget_per_run = *budget;
  }
  if (auto layout = r.Get<std::string>("rules", "layout", false); layout) {
    auto l = ParseNeuronLayout(*layout);
    if (!l.ok()) r.Fail("rules.layout", l.status().message());
    else c.rules.layout = l.value();
  }
  // The configurable rulings ([rules] but the layout, [scaffold]): through the open choices'
  // registry, which variants set too.
  for (const OpenChoice& choice : OpenChoices()) {
    const std::string name(choice.name);
    if (name.rfind("model.", 0) == 0) continue;  // a variant's only
    const toml::node* node = root.at_path(name).node();
    if (node == nullptr) continue;
    auto value = ToChoiceValue(*node);
    if (!value) r.Fail(name, "must be a number, a string or true/false");
    else if (Status s = choice.set(c, *value); !s.ok()) r.Fail(name, s.message());
  }
  if (auto v = r.Get<bool>("store", "record_evaluations", false); v) c.record_evaluations = *v;
  if (auto v = r.Get<std::int64_t>("store", "checkpoint_every", false); v) {
    if (*v < 1 || *v > 1000000) r.Fail("store.checkpoint_every", "must be between 1 and 1000000");
    c.checkpoint_every = static_cast<int>(*v);
  }
  if (const toml::node* node = root.at_path("scheduler.speculation").node()) {
    if (node->is_string() && node->value<std::string>() == "auto") {
      c.scheduler.speculation = kSpeculationAuto;
    } else if (node->is_integer() && *node->value<std::int64_t>() >= 1 &&
               *node->value<std::int64_t>() <= kMaxSpeculation) {
      c.scheduler.speculation = static_cast<int>(*node->value<std::int64_t>());
    } else {
      r.Fail("scheduler.speculation",
             "must be \"auto\" or an integer from 1 (none) to " + std::to_string(kMaxSpeculation));
    }
  }
  if (auto verify = r.Get<std::string>("scheduler", "verify", false); verify) {
    if (auto policy = ParseVerifyPolicy(*verify); policy.ok()) c.scheduler.verify = policy.value();
    else r.Fail("scheduler.verify", "must be \"none\", \"adopted\" or \"all\", not \"" + *verify + "\"");
  }
  if (auto sample = r.Get<double>("scheduler", "verify_sample", false); sample) {
    if (std::isfinite(*sample) && *sample >= 0 && *sample <= 1) c.scheduler.verify_sample = *sample;
    else r.Fail("scheduler.verify_sample", "must be a fraction from 0 (no spot checks) to 1");
  }
  if (const toml::node* node = root.at_path("scheduler.confirm_machines").node()) {
    // Written as 1, 2 or "auto" (an integer or a string: either reads).
    const std::string text = node->is_integer()  ? std::to_string(*node->value<std::int64_t>())
                             : node->is_string() ? *node->value<std::string>()
                                                 : std::string("(not a number or a string)");
    if (auto n = ParseConfirmMachines(text); n.ok()) c.scheduler.confirm_machines = n.value();
    else r.Fail("scheduler.confirm_machines", n.status().message());
  }
  if (!r.ok()) return r.status();
  if (const toml::node* variants = root.get("variants")) {
    if (Status s = ParseVariants(*variants, c, source); !s.ok()) return s;
  }
  // Checked last: it depends on the genome size of every regime.
  for (int v = 0; v < c.variant_count(); ++v) {
    const CampaignConfig variant = VariantConfig(c, v);
    for (Morphology m : c.regimes) {
      const double size = static_cast<double>(GenomeShape::For(m, c.rules.layout).size());
      const double n = variant.expected_replacements;
      if (!std::isfinite(n) || n <= 0 || n > size) {
        return Status::InvalidArgument(std::string(source) + ": " +
                                       (c.variants.empty() ? "" : "variant '" + VariantName(c, v) + "': ") +
                                       "rules.expected_replacements: must be in (0, genome size " +
                                       std::to_string(static_cast<int>(size)) + "]");
      }
    }
  }
  return c;
}

std::string_view PresetText(std::string_view name) {
  if (name == "demo") return kDemoPreset;
  if (name == "paper") return kPaperPreset;
  if (name == "trials") return kTrialsPreset;
  if (name == "variants") return kVariantsPreset;
  return {};
}

Result<CampaignConfig> LoadCampaignConfig(const std::string& preset_or_path) {
  if (std::string_view preset = PresetText(preset_or_path); !preset.empty()) {
    return ParseCampaignConfig(preset, "preset " + preset_or_path);
  }
  std::ifstream in(preset_or_path);
  if (!in) {
    return Status::IoError("cannot read campaign config '" + preset_or_path +
                           "' (not a preset: demo, trials, variants, paper; and not a readable file)");
  }
  std::stringstream text;
  text << in.rdbuf();
  return ParseCampaignConfig(text.str(), preset_or_path);
}

std::string FormatCampaignConfig(const CampaignConfig& c) {
  toml::array regimes, distances;
  for (Morphology m : c.regimes) regimes.push_back(std::string(MorphologyName(m)));
  for (double d : c.initial_distances) distances.push_back(d);
  toml::table root{
      {"campaign", toml::table{{"name", c.name},
                               {"seed", static_cast<std::int64_t>(c.seed)},
                               {"regimes", regimes},
                               {"initial_distances", distances},
                               {"runs_per_trial", c.runs_per_trial}}},
      {"budget", toml::table{{"unit", std::string(BudgetUnitName(c.budget_unit))}, {"per_run", c.budget_per_run}}},
      {"rules", toml::table{{"layout", std::string(NeuronLayoutName(c.rules.layout))},
                            {"integrator", std::string(IntegratorName(c.rules.integrator))},
                            {"touch", std::string(TouchRuleName(c.rules.touch))},
                            {"bias_range", c.bias_range},
                            {"expected_replacements", c.expected_replacements}}},
      {"scaffold", toml::table{{"initial_steps", c.scaffold.initial_steps},
                               {"harden_distance", c.scaffold.harden_distance},
                               {"ease_steps", c.scaffold.ease_steps},
                               {"failure_generations", c.scaffold.failure_generations}}},
      {"store", toml::table{{"record_evaluations", c.record_evaluations}, {"checkpoint_every", c.checkpoint_every}}},
  };
  // The scheduler's settings do not change the lineage: written only when not the defaults, so that
  // the canonical text of a campaign that never set them stays what earlier chainlabs stored.
  if (c.scheduler != SchedulerSettings{}) {
    toml::table scheduler;
    if (c.scheduler.speculation == kSpeculationAuto) scheduler.insert("speculation", "auto");
    else scheduler.insert("speculation", c.scheduler.speculation);
    scheduler.insert("verify", std::string(VerifyPolicyName(c.scheduler.verify)));
    scheduler.insert("verify_sample", c.scheduler.verify_sample);
    // (written only when set: a campaign text of an earlier chainlab that set the others stays as it was)
    if (c.scheduler.confirm_machines != kConfirmMachinesAuto) scheduler.insert("confirm_machines", c.scheduler.confirm_machines);
    root.insert("scheduler", std::move(scheduler));
  }
  // Only where the campaign has variants: a campaign without them keeps the text it always had.
  if (!c.variants.empty()) {
    toml::array variants;
    for (const Variant& v : c.variants) {
      toml::table table{{"name", v.name}};
      for (const auto& [key, value] : v.settings) {
        std::visit([&, &key = key](const auto& x) { table.insert(key, x); }, value);
      }
      variants.push_back(std::move(table));
    }
    root.insert("variants", std::move(variants));
  }
  std::ostringstream out;
  out << root << "\n";
  return out.str();
}

std::vector<int> TrialNumbers(const CampaignConfig& config) {
  std::vector<int> paper, plain;
  for (std::size_t t = 0; t < config.initial_distances.size(); ++t) {
    const double k = config.initial_distances[t] / 0.5;
    plain.push_back(static_cast<int>(t) + 1);
    if (k == std::floor(k) && k >= 0 && k <= 6) paper.push_back(static_cast<int>(k) + 1);
  }
  return paper.size() == plain.size() ? paper : plain;
}

std::vector<int> TrialOrder(const CampaignConfig& config) {
  std::vector<int> order(config.initial_distances.size());
  for (std::size_t t = 0; t < order.size(); ++t) order[t] = static_cast<int>(t);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return config.initial_distances[static_cast<std::size_t>(a)] < config.initial_distances[static_cast<std::size_t>(b)];
  });
  return order;
}

std::vector<std::string> RegimeNames(const CampaignConfig& config) {
  std::vector<std::string> paper, plain;
  for (std::size_t g = 0; g < config.regimes.size(); ++g) {
    const Morphology m = config.regimes[g];
    plain.push_back(std::to_string(g + 1));
    if (std::count(config.regimes.begin(), config.regimes.end(), m) == 1) {
      paper.push_back(m == Morphology::kQuadruped ? "I" : "II");
    }
  }
  return paper.size() == plain.size() ? paper : plain;
}

CampaignConfig VariantConfig(const CampaignConfig& config, int v) {
  CampaignConfig out = config;
  if (config.variants.empty()) return out;
  for (const auto& [key, value] : config.variants[static_cast<std::size_t>(v)].settings) {
    (void)FindOpenChoice(key)->set(out, value);  // (checked when the config was parsed)
  }
  return out;
}

std::string VariantName(const CampaignConfig& config, int v) {
  return config.variants.empty() ? kDefaultVariantName : config.variants[static_cast<std::size_t>(v)].name;
}

bool SameCampaign(const CampaignConfig& a, const CampaignConfig& b) {
  CampaignConfig b_scheduled_as_a = b;
  b_scheduled_as_a.scheduler = a.scheduler;
  return FormatCampaignConfig(a) == FormatCampaignConfig(b_scheduled_as_a);
}

}  // namespace chainlab
