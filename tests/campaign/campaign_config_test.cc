// Tests of campaign/campaign_config.h: the shipped presets parse to the campaigns docs/config.md
// describes, the canonical rendering round-trips, and every malformed config is refused with an
// error naming the key (or the line) and the problem.
#include "campaign/campaign_config.h"
#include "campaign/hill_climber.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <string_view>
#include <vector>

#include "common/genome.h"
#include "common/morphology.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;

// `text` with the first occurrence of `from` replaced by `to` (fails the test if `from` is absent,
// so that a preset edit cannot silently make a test vacuous).
std::string With(std::string text, std::string_view from, std::string_view to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "no '" << from << "' in:\n" << text;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The trials preset's text (the many-trial campaign) with the first occurrence of `from` replaced by `to`.
std::string TrialsWith(std::string_view from, std::string_view to) {
  return With(std::string(PresetText("trials")), from, to);
}

// The error message of parsing `text`, or a failure if it parses.
std::string ErrorOf(const std::string& text, std::string_view source = "test.toml") {
  auto parsed = ParseCampaignConfig(text, source);
  EXPECT_FALSE(parsed.ok()) << "parsed, but should have been refused:\n" << text;
  return parsed.ok() ? std::string() : parsed.status().message();
}

TEST(CampaignConfigPresets, PaperIsTwoRegimesSevenTrialsHundredRunsOfEighteen2008CpuHoursInSteps) {
  auto paper = LoadCampaignConfig("paper");
  ASSERT_TRUE(paper.ok()) << paper.status().message();
  const CampaignConfig& c = paper.value();
  EXPECT_EQ(c.name, "paper");
  ASSERT_EQ(c.regimes.size(), 2u);
  EXPECT_EQ(c.regimes[0], Morphology::kQuadruped);
  EXPECT_EQ(c.regimes[1], Morphology::kHexapod);
  EXPECT_EQ(c.trials(), 7);
  EXPECT_EQ(c.runs_per_trial, 100);
  EXPECT_EQ(c.total_runs(), 1400);
  // 18 h of a 2008 core at an assumed 272 us per quadruped step (campaign/presets/paper.toml).
  EXPECT_EQ(c.budget_unit, BudgetUnit::kSteps);
  EXPECT_EQ(c.budget_per_run, 240e6);
  const std::vector<double> distances = {0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0};
  EXPECT_EQ(c.initial_distances, distances);
  // The rulings' defaults.
  EXPECT_EQ(c.expected_replacements, 10.0);
  EXPECT_EQ(c.scaffold.initial_steps, 100);
  EXPECT_EQ(c.scaffold.harden_distance, 0.01);
  EXPECT_EQ(c.scaffold.ease_steps, 10);
  EXPECT_EQ(c.scaffold.failure_generations, 100);
  EXPECT_EQ(c.rules.layout, NeuronLayout::kStandard);
  EXPECT_EQ(c.rules.ranges.bias.lo, -1.0);
  EXPECT_EQ(c.rules.ranges.bias.hi, 1.0);
}

TEST(CampaignConfigPresets, DemoIsOneQuadrupedRunAtDistanceZeroWithAStepsBudget) {
  auto demo = LoadCampaignConfig("demo");
  ASSERT_TRUE(demo.ok()) << demo.status().message();
  const CampaignConfig& c = demo.value();
  EXPECT_EQ(c.name, "demo");
  EXPECT_EQ(c.seed, 1729u);  // the run the issue measured: 1.0 m after 0.56 M steps
  ASSERT_EQ(c.regimes.size(), 1u);
  EXPECT_EQ(c.regimes[0], Morphology::kQuadruped);
  EXPECT_EQ(c.initial_distances, std::vector<double>{0.0});
  EXPECT_EQ(c.total_runs(), 1);
  EXPECT_EQ(c.budget_unit, BudgetUnit::kSteps);
  EXPECT_EQ(c.budget_per_run, 1200000.0);
}

TEST(CampaignConfigPresets, TrialsHasBothRegimesAndSevenTrialsWithAStepsBudget) {
  auto trials = LoadCampaignConfig("trials");
  ASSERT_TRUE(trials.ok()) << trials.status().message();
  const CampaignConfig& c = trials.value();
  EXPECT_EQ(c.name, "trials");
  ASSERT_EQ(c.regimes.size(), 2u);
  EXPECT_EQ(c.regimes[0], Morphology::kQuadruped);
  EXPECT_EQ(c.regimes[1], Morphology::kHexapod);
  EXPECT_EQ(c.trials(), 7);
  EXPECT_EQ(c.total_runs(), 2 * 7 * c.runs_per_trial);
  EXPECT_EQ(c.budget_unit, BudgetUnit::kSteps);
  EXPECT_GT(c.budget_per_run, 0.0);
}

TEST(CampaignConfigPresets, UnknownPresetNameHasNoText) {
  EXPECT_FALSE(PresetText("demo").empty());
  EXPECT_FALSE(PresetText("paper").empty());
  EXPECT_FALSE(PresetText("trials").empty());
  EXPECT_TRUE(PresetText("octopus").empty());
}

void ExpectSameConfig(const CampaignConfig& a, const CampaignConfig& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.regimes, b.regimes);
  EXPECT_EQ(a.initial_distances, b.initial_distances);
  EXPECT_EQ(a.runs_per_trial, b.runs_per_trial);
  EXPECT_EQ(a.budget_unit, b.budget_unit);
  EXPECT_EQ(a.budget_per_run, b.budget_per_run);
  EXPECT_EQ(a.rules.layout, b.rules.layout);
  EXPECT_EQ(a.rules.integrator, b.rules.integrator);
  EXPECT_EQ(a.rules.touch, b.rules.touch);
  EXPECT_EQ(a.rules.ranges.bias.lo, b.rules.ranges.bias.lo);
  EXPECT_EQ(a.rules.ranges.bias.hi, b.rules.ranges.bias.hi);
  EXPECT_EQ(a.bias_range, b.bias_range);
  EXPECT_EQ(a.expected_replacements, b.expected_replacements);
  EXPECT_EQ(a.scaffold.initial_steps, b.scaffold.initial_steps);
  EXPECT_EQ(a.scaffold.harden_distance, b.scaffold.harden_distance);
  EXPECT_EQ(a.scaffold.ease_steps, b.scaffold.ease_steps);
  EXPECT_EQ(a.scaffold.failure_generations, b.scaffold.failure_generations);
  EXPECT_EQ(a.record_evaluations, b.record_evaluations);
  EXPECT_EQ(a.checkpoint_every, b.checkpoint_every);
}

TEST(CampaignConfigFormat, PresetsRoundTripThroughTheCanonicalForm) {
  for (const char* preset : {"demo", "trials", "paper"}) {
    SCOPED_TRACE(preset);
    auto config = LoadCampaignConfig(preset);
    ASSERT_TRUE(config.ok()) << config.status().message();
    const std::string formatted = FormatCampaignConfig(config.value());
    auto reparsed = ParseCampaignConfig(formatted, "formatted");
    ASSERT_TRUE(reparsed.ok()) << reparsed.status().message() << "\n" << formatted;
    EXPECT_EQ(FormatCampaignConfig(reparsed.value()), formatted);
    ExpectSameConfig(reparsed.value(), config.value());
  }
}

TEST(CampaignConfigFormat, NonDefaultValuesAndInexactDoublesRoundTripExactly) {
  const std::string text = R"(
[campaign]
name = "odd \"name\""
seed = 9007199254740993
regimes = ["hexapod"]
initial_distances = [0.30000000000000004, 0.1, 2.0]
runs_per_trial = 3
[budget]
unit = "cpu_seconds"
per_run = 12.345678901234567
[rules]
layout = "compact"
integrator = "euler"
touch = "any"
bias_range = 4
expected_replacements = 1.5
[scaffold]
initial_steps = 7
harden_distance = 0.123456789012345678
ease_steps = 0
failure_generations = 5
[store]
record_evaluations = true
checkpoint_every = 3
)";
  auto config = ParseCampaignConfig(text, "custom");
  ASSERT_TRUE(config.ok()) << config.status().message();
  EXPECT_EQ(config.value().seed, 9007199254740993ull);  // not representable as a double
  EXPECT_EQ(config.value().initial_distances[0], 0.1 + 0.2);
  const std::string formatted = FormatCampaignConfig(config.value());
  auto reparsed = ParseCampaignConfig(formatted, "formatted");
  ASSERT_TRUE(reparsed.ok()) << reparsed.status().message() << "\n" << formatted;
  ExpectSameConfig(reparsed.value(), config.value());
  EXPECT_EQ(FormatCampaignConfig(reparsed.value()), formatted);
}

TEST(CampaignConfigScheduler, ConfirmMachinesIsOneTwoOrAutoAndWrittenOnlyWhenSet) {
  auto plain = ParseCampaignConfig(PresetText("trials"), "trials");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain.value().scheduler.confirm_machines, kConfirmMachinesAuto) << "the default";
  EXPECT_EQ(FormatCampaignConfig(plain.value()).find("confirm_machines"), std::string::npos)
      << "a campaign that never set it keeps the canonical text earlier chainlabs stored";
  for (const auto& [written, value] : std::vector<std::pair<std::string, int>>{
           {"1", 1}, {"2", 2}, {"\"2\"", 2}, {"\"auto\"", kConfirmMachinesAuto}}) {
    auto c = ParseCampaignConfig(std::string(PresetText("trials")) + "[scheduler]\nconfirm_machines = " + written + "\n", "t");
    ASSERT_TRUE(c.ok()) << written << ": " << c.status().message();
    EXPECT_EQ(c.value().scheduler.confirm_machines, value) << written;
    auto again = ParseCampaignConfig(FormatCampaignConfig(c.value()), "formatted");
    ASSERT_TRUE(again.ok()) << again.status().message();
    EXPECT_EQ(again.value().scheduler.confirm_machines, value) << "round trip of " << written;
  }
  for (const std::string bad : {"3", "0", "\"two\"", "1.5"}) {
    auto c = ParseCampaignConfig(std::string(PresetText("trials")) + "[scheduler]\nconfirm_machines = " + bad + "\n", "t");
    ASSERT_FALSE(c.ok()) << bad;
    EXPECT_TRUE(Contains(c.status().message(), "scheduler.confirm_machines")) << c.status().message();
  }
}

std::string WithVariants(const std::string& variants) { return std::string(PresetText("trials")) + variants; }

TEST(CampaignConfigVariants, ACampaignWithoutVariantsHasOneThatSetsNothing) {
  auto c = ParseCampaignConfig(PresetText("trials"), "trials");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c.value().variant_count(), 1);
  EXPECT_EQ(VariantName(c.value(), 0), "default");
  EXPECT_EQ(c.value().total_runs(), 2 * 7 * 2);
  EXPECT_EQ(FormatCampaignConfig(c.value()).find("variants"), std::string::npos)
      << "the canonical text of a campaign without variants is what it always was";
  EXPECT_EQ(VariantConfig(c.value(), 0).model, ModelParameters{});
  EXPECT_EQ(RunId(c.value(), 1, 6, 0, 1), 2 * 7 * 2 - 1) << "the numbering of a campaign without variants";
}

TEST(CampaignConfigVariants, VariantsSetOpenChoicesAndRoundTripWhateverTheSpelling) {
  auto c = ParseCampaignConfig(WithVariants("[[variants]]\nname = \"default\"\n"
                                            "[[variants]]\nname = \"low\"\nscaffold.ease_steps = 100\n"
                                            "model.back_sensor_x = 0.9\n\"model.fitness_form\" = \"eqn3\"\n"
                                            "[[variants]]\nname = \"claw\"\n[variants.model]\nclaw_base_z = -0.35\n"),
                               "v");
  ASSERT_TRUE(c.ok()) << c.status().message();
  const CampaignConfig& config = c.value();
  ASSERT_EQ(config.variant_count(), 3);
  EXPECT_EQ(config.total_runs(), 2 * 7 * 3 * 2);
  const CampaignConfig low = VariantConfig(config, 1);
  EXPECT_EQ(low.scaffold.ease_steps, 100);
  EXPECT_EQ(low.model.back_sensor_x, 0.9);
  EXPECT_EQ(low.model.fitness_form, FitnessForm::kEqn3);
  EXPECT_EQ(low.model.claw_base_z, ModelParameters{}.claw_base_z);
  EXPECT_EQ(VariantConfig(config, 2).model.claw_base_z, -0.35);
  EXPECT_EQ(VariantConfig(config, 0).scaffold.ease_steps, config.scaffold.ease_steps);
  // Settings in the registry's order (model before scaffold), whatever order they were written in.
  ASSERT_EQ(config.variants[1].settings.size(), 3u);
  EXPECT_EQ(config.variants[1].settings[0].first, "model.back_sensor_x");
  EXPECT_EQ(config.variants[1].settings[2].first, "scaffold.ease_steps");
  auto again = ParseCampaignConfig(FormatCampaignConfig(config), "formatted");
  ASSERT_TRUE(again.ok()) << again.status().message() << "\n" << FormatCampaignConfig(config);
  EXPECT_EQ(again.value().variants, config.variants);
  EXPECT_EQ(FormatCampaignConfig(again.value()), FormatCampaignConfig(config));
  EXPECT_TRUE(SameCampaign(config, again.value()));
  // Run ids: regime x trial x variant x index.
  const RunState s = InitialRunState(config, RunId(config, 1, 3, 2, 1));
  EXPECT_EQ(std::vector<int>({s.regime, s.trial, s.variant, s.index}), std::vector<int>({1, 3, 2, 1}));
  EXPECT_EQ(InitialRunState(config, RunId(config, 0, 0, 1, 0)).evaluation_steps, config.scaffold.initial_steps);
  EXPECT_EQ(InitialRunState(config, RunId(config, 1, 3, 2, 1)).seed_key(),
            InitialRunState(config, RunId(config, 1, 3, 0, 1)).seed_key())
      << "the same place draws the same numbers in every variant";
}

TEST(CampaignConfigVariants, BadVariantsAreRefusedNamingTheVariantAndTheKey) {
  const auto error = [](const std::string& variants) { return ErrorOf(WithVariants(variants), "v.toml"); };
  const std::string unknown = error("[[variants]]\nname = \"a\"\nmodel.back_sensor_q = 1.0\n");
  EXPECT_TRUE(Contains(unknown, "variant 'a'")) << unknown;
  EXPECT_TRUE(Contains(unknown, "model.back_sensor_q: unknown key")) << unknown;
  const std::string layout = error("[[variants]]\nname = \"a\"\nrules.layout = \"compact\"\n");
  EXPECT_TRUE(Contains(layout, "rules.layout: a variant may not set it: changes the genome's size")) << layout;
  EXPECT_TRUE(Contains(error("[[variants]]\nname = \"a\"\nmodel.target_mass = 2.0\n"), "Table 1"));
  EXPECT_TRUE(Contains(error("[[variants]]\nname = \"a\"\nmodel.time_step = 0.01\n"), "step size"));
  EXPECT_TRUE(Contains(error("[[variants]]\nname = \"a\"\nbudget.per_run = 5\n"), "budget.per_run: a variant may not"));
  const std::string range = error("[[variants]]\nname = \"far\"\nmodel.back_sensor_x = 3.0\n");
  EXPECT_TRUE(Contains(range, "variant 'far': model.back_sensor_x: must be a number from -1.5 to 1.5")) << range;
  EXPECT_TRUE(Contains(error("[[variants]]\nname = \"a\"\nmodel.still_window_steps = 2.5\n"), "must be an integer"));
  EXPECT_TRUE(Contains(error("[[variants]]\nname = \"a\"\nmodel.fitness_form = \"eqn4\"\n"), "eqn3"));
  const std::string twice = error("[[variants]]\nname = \"a\"\n[[variants]]\nname = \"a\"\n");
  EXPECT_TRUE(Contains(twice, "variant name 'a' is used twice")) << twice;
  EXPECT_TRUE(Contains(error("[[variants]]\nmodel.servo_gain = 4.0\n"), "variants[1].name"));
  EXPECT_TRUE(Contains(error("[[variants]]\nname = \"a b\"\n"), "variants[1].name"));
  EXPECT_TRUE(Contains(ErrorOf("variants = []\n" + std::string(PresetText("trials"))), "at least one"));
  EXPECT_TRUE(Contains(error("[[variants]]\nname = \"a\"\nrules.expected_replacements = 1000.0\n"),
                       "variant 'a': rules.expected_replacements"));
}

TEST(CampaignConfigFormat, DifferentConfigsFormatDifferently) {
  auto a = ParseCampaignConfig(PresetText("trials"), "a");
  auto b = ParseCampaignConfig(TrialsWith("runs_per_trial = 2", "runs_per_trial = 3"), "b");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(FormatCampaignConfig(a.value()), FormatCampaignConfig(b.value()));
}

TEST(CampaignConfigRules, BiasRangeFourWidensThetaOnly) {
  auto config = ParseCampaignConfig(TrialsWith("bias_range = 1.0", "bias_range = 4"), "wide");
  ASSERT_TRUE(config.ok()) << config.status().message();
  const GeneRanges& r = config.value().rules.ranges;
  EXPECT_EQ(config.value().bias_range, 4.0);
  EXPECT_EQ(r.bias.lo, -4.0);
  EXPECT_EQ(r.bias.hi, 4.0);
  const GeneRanges paper = PaperRanges();
  EXPECT_EQ(r.tau.lo, paper.tau.lo);
  EXPECT_EQ(r.tau.hi, paper.tau.hi);
  EXPECT_EQ(r.weight.lo, paper.weight.lo);
  EXPECT_EQ(r.weight.hi, paper.weight.hi);
  EXPECT_EQ(r.sensor_weight.lo, paper.sensor_weight.lo);
  EXPECT_EQ(r.sensor_weight.hi, paper.sensor_weight.hi);
}

TEST(CampaignConfigRules, OptionalKeysTakeTheRulingsDefaults) {
  const std::string minimal = R"(
[campaign]
name = "min"
seed = 0
regimes = ["quadruped"]
initial_distances = [0]
runs_per_trial = 1
[budget]
unit = "steps"
per_run = 10
)";
  auto config = ParseCampaignConfig(minimal, "minimal");
  ASSERT_TRUE(config.ok()) << config.status().message();
  const CampaignConfig& c = config.value();
  EXPECT_EQ(c.rules.layout, NeuronLayout::kStandard);
  EXPECT_EQ(c.bias_range, 1.0);
  EXPECT_EQ(c.expected_replacements, 10.0);
  EXPECT_EQ(c.scaffold.initial_steps, 100);
  EXPECT_EQ(c.scaffold.harden_distance, 0.01);
  EXPECT_EQ(c.scaffold.ease_steps, 10);
  EXPECT_EQ(c.scaffold.failure_generations, 100);
  EXPECT_FALSE(c.record_evaluations);
  EXPECT_EQ(c.checkpoint_every, 64);
  EXPECT_EQ(c.initial_distances, std::vector<double>{0.0});  // an integer is a number of metres too
}

TEST(CampaignConfigRules, ExpectedReplacementsUpToTheSmallestGenomeSize) {
  const std::string both = "regimes = [\"quadruped\", \"hexapod\"]";
  const std::string expected = "expected_replacements = 10.0";
  // Quadruped, standard layout: 209 genes; 209 is allowed, 210 is not.
  const std::string quadruped = TrialsWith(both, "regimes = [\"quadruped\"]");
  auto at_size = ParseCampaignConfig(With(quadruped, expected, "expected_replacements = 209"), "q");
  EXPECT_TRUE(at_size.ok()) << at_size.status().message();
  const std::string message = ErrorOf(With(quadruped, expected, "expected_replacements = 210"));
  EXPECT_TRUE(Contains(message, "rules.expected_replacements"));
  EXPECT_TRUE(Contains(message, "209"));

  // A hexapod-only campaign (345 genes) accepts 300; a campaign with the quadruped too does not.
  const std::string hexapod = TrialsWith(both, "regimes = [\"hexapod\"]");
  auto hexapod300 = ParseCampaignConfig(With(hexapod, expected, "expected_replacements = 300"), "h");
  EXPECT_TRUE(hexapod300.ok()) << hexapod300.status().message();
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith(expected, "expected_replacements = 300")), "209"));
  // The compact layout's quadruped has 180 genes.
  const std::string compact = With(quadruped, "layout = \"standard\"", "layout = \"compact\"");
  EXPECT_TRUE(Contains(ErrorOf(With(compact, expected, "expected_replacements = 181")), "180"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith(expected, "expected_replacements = 0")), "rules.expected_replacements"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith(expected, "expected_replacements = -1")), "rules.expected_replacements"));
}

TEST(CampaignConfigErrors, UnknownKeyIsNamed) {
  const std::string message = ErrorOf(TrialsWith("seed = 2008\n", "seed = 2008\nsed = 2008\n"), "demo.toml");
  EXPECT_TRUE(Contains(message, "demo.toml"));
  EXPECT_TRUE(Contains(message, "campaign.sed"));
  EXPECT_TRUE(Contains(message, "unknown"));
}

TEST(CampaignConfigErrors, UnknownSectionIsNamed) {
  const std::string message = ErrorOf(TrialsWith("[store]", "[storage]"));
  EXPECT_TRUE(Contains(message, "storage"));
  EXPECT_TRUE(Contains(message, "unknown section"));
}

TEST(CampaignConfigErrors, MissingRequiredKeyIsNamed) {
  const std::string message = ErrorOf(TrialsWith("seed = 2008\n", ""));
  EXPECT_TRUE(Contains(message, "campaign.seed"));
  EXPECT_TRUE(Contains(message, "missing"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("per_run = 120000", "")), "budget.per_run: missing"));
}

TEST(CampaignConfigErrors, WrongTypeIsNamed) {
  const std::string message = ErrorOf(TrialsWith("runs_per_trial = 2", "runs_per_trial = \"two\""));
  EXPECT_TRUE(Contains(message, "campaign.runs_per_trial"));
  EXPECT_TRUE(Contains(message, "integer"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("runs_per_trial = 2", "runs_per_trial = 2.5")), "campaign.runs_per_trial"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("record_evaluations = false", "record_evaluations = 0")),
                       "store.record_evaluations"));
  EXPECT_TRUE(
      Contains(ErrorOf(TrialsWith("per_run = 120000", "per_run = \"lots\"")), "budget.per_run: must be a number"));
}

TEST(CampaignConfigErrors, SectionThatIsNotATableIsNamed) {
  const std::string text = "campaign = 3\n" + TrialsWith("[campaign]", "[other]");
  EXPECT_TRUE(Contains(ErrorOf(text), "campaign: must be a table"));
}

TEST(CampaignConfigErrors, OutOfRangeValuesAreNamed) {
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("per_run = 120000", "per_run = 0"), "demo.toml"),
                       "demo.toml: budget.per_run: must be > 0"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("per_run = 120000", "per_run = -5")), "budget.per_run"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("per_run = 120000", "per_run = nan")), "budget.per_run"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("runs_per_trial = 2", "runs_per_trial = 0")), "campaign.runs_per_trial"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("seed = 2008", "seed = -1")), "campaign.seed"));

  const std::string negative = ErrorOf(TrialsWith("[0.0, 0.5,", "[0.0, -0.5,"));
  EXPECT_TRUE(Contains(negative, "campaign.initial_distances"));
  EXPECT_TRUE(Contains(negative, ">= 0"));
  EXPECT_TRUE(
      Contains(ErrorOf(TrialsWith("initial_distances = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]", "initial_distances = []")),
               "campaign.initial_distances"));

  const std::string octopod = ErrorOf(TrialsWith("\"hexapod\"]", "\"octopod\"]"));
  EXPECT_TRUE(Contains(octopod, "campaign.regimes"));
  EXPECT_TRUE(Contains(octopod, "octopod"));
  EXPECT_TRUE(
      Contains(ErrorOf(TrialsWith("regimes = [\"quadruped\", \"hexapod\"]", "regimes = []")), "campaign.regimes"));

  const std::string hours = ErrorOf(TrialsWith("unit = \"steps\"", "unit = \"hours\""));
  EXPECT_TRUE(Contains(hours, "budget.unit"));
  EXPECT_TRUE(Contains(hours, "hours"));

  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("bias_range = 1.0", "bias_range = 0")), "rules.bias_range"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("layout = \"standard\"", "layout = \"tiny\"")), "rules.layout"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("integrator = \"rk4\"", "integrator = \"leapfrog\"")), "rules.integrator"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("touch = \"target\"", "touch = \"some\"")), "rules.touch"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("initial_steps = 100", "initial_steps = 0")), "scaffold.initial_steps"));
  EXPECT_TRUE(
      Contains(ErrorOf(TrialsWith("harden_distance = 0.01", "harden_distance = 0")), "scaffold.harden_distance"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("ease_steps = 10", "ease_steps = -1")), "scaffold.ease_steps"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("failure_generations = 100", "failure_generations = 0")),
                       "scaffold.failure_generations"));
  EXPECT_TRUE(Contains(ErrorOf(TrialsWith("checkpoint_every = 64", "checkpoint_every = 0")), "store.checkpoint_every"));
}

TEST(CampaignConfigErrors, TomlSyntaxErrorGivesSourceLineAndColumn) {
  const std::string text = "[campaign]\nname = \"x\"\nseed = = 3\n";
  const std::string message = ErrorOf(text, "broken.toml");
  EXPECT_TRUE(std::regex_search(message, std::regex("^broken\\.toml:3:[0-9]+: ")))
      << "no 'broken.toml:3:<column>: ' prefix in: " << message;
}

TEST(CampaignConfigErrors, UnreadableFileIsNamed) {
  const std::string path = "/nonexistent-chainlab-dir/campaign.toml";
  auto config = LoadCampaignConfig(path);
  ASSERT_FALSE(config.ok());
  EXPECT_EQ(config.status().code(), Status::Code::kIoError);
  EXPECT_TRUE(Contains(config.status().message(), path));
}

TEST(CampaignConfigFiles, AFileIsReadAndItsPathNamesItsErrors) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "campaign_config_test";
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "good.toml").string();
  const std::string bad = (dir / "bad.toml").string();
  std::ofstream(good) << TrialsWith("runs_per_trial = 2", "runs_per_trial = 5");
  std::ofstream(bad) << TrialsWith("per_run = 120000", "per_run = 0");
  auto loaded = LoadCampaignConfig(good);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  EXPECT_EQ(loaded.value().runs_per_trial, 5);
  auto refused = LoadCampaignConfig(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_TRUE(Contains(refused.status().message(), bad + ": budget.per_run"));
  std::filesystem::remove_all(dir);
}

TEST(TrialNumbers, ThePapersDistancesGetThePapersNumbersOthersTheirOrder) {
  CampaignConfig c;
  c.initial_distances = {0.0, 1.0, 2.0, 3.0};
  EXPECT_EQ(TrialNumbers(c), (std::vector<int>{1, 3, 5, 7}));  // d = 1.0 m is the paper's trial 3
  c.initial_distances = {0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0};
  EXPECT_EQ(TrialNumbers(c), (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
  c.initial_distances = {0.0, 0.25};
  EXPECT_EQ(TrialNumbers(c), (std::vector<int>{1, 2}));
  c.initial_distances = {3.5};
  EXPECT_EQ(TrialNumbers(c), (std::vector<int>{1}));
}

TEST(TrialOrder, TrialsAreListedByDistanceWhateverTheConfigsOrder) {
  CampaignConfig c;
  c.initial_distances = {0.0, 3.0, 1.0, 2.0};  // a campaign grown by 1.0 and 2.0 m (the Fig. 4 plan's)
  EXPECT_EQ(TrialOrder(c), (std::vector<int>{0, 2, 3, 1}));
  EXPECT_EQ(TrialNumbers(c), (std::vector<int>{1, 7, 3, 5}));  // the numbers stay the trials' own
  c.initial_distances = {1.0, 0.0};
  EXPECT_EQ(TrialOrder(c), (std::vector<int>{1, 0}));
  c.initial_distances = {0.0, 0.5, 1.0};
  EXPECT_EQ(TrialOrder(c), (std::vector<int>{0, 1, 2}));
  c.initial_distances = {};
  EXPECT_EQ(TrialOrder(c), (std::vector<int>{}));
}

TEST(RegimeNames, EachRobotOfItsOwnGetsThePapersNumeralWhateverTheOrder) {
  using V = std::vector<std::string>;
  CampaignConfig c;
  c.regimes = {Morphology::kHexapod};  // a hexapod-only campaign is the paper's regime II, not "I"
  EXPECT_EQ(RegimeNames(c), (V{"II"}));
  c.regimes = {Morphology::kHexapod, Morphology::kQuadruped};
  EXPECT_EQ(RegimeNames(c), (V{"II", "I"}));
  c.regimes = {Morphology::kQuadruped, Morphology::kHexapod};
  EXPECT_EQ(RegimeNames(c), (V{"I", "II"}));
  c.regimes = {Morphology::kQuadruped, Morphology::kQuadruped};  // a robot listed twice: by place
  EXPECT_EQ(RegimeNames(c), (V{"1", "2"}));
  c.regimes = {Morphology::kQuadruped, Morphology::kHexapod, Morphology::kHexapod};
  EXPECT_EQ(RegimeNames(c), (V{"1", "2", "3"}));
}

}  // namespace
}  // namespace chainlab
