// Tests of campaign/growth.h: which config changes are a growth (a larger steps budget, more runs per
// trial), the refusals naming the field, and how run ids map when runs are added.
#include "campaign/growth.h"

#include <gtest/gtest.h>

#include "campaign/hill_climber.h"

namespace chainlab {
namespace {

CampaignConfig Trials() {
  auto config = LoadCampaignConfig("trials");  // 2 regimes x 7 trials x 2 runs, 120,000 steps
  EXPECT_TRUE(config.ok());
  return config.value();
}

TEST(GrowthChanges, ALargerStepsBudgetAndMoreRunsAreTheTwoGrowths) {
  CampaignConfig grown = Trials();
  grown.budget_per_run = 500000;
  grown.runs_per_trial = 5;
  grown.scheduler.speculation = 3;  // not the campaign's: ignored
  auto changes = GrowthChanges(Trials(), grown);
  ASSERT_TRUE(changes.ok()) << changes.status().message();
  ASSERT_EQ(changes.value().size(), 2u);
  EXPECT_EQ(changes.value()[0].field, "budget.per_run");
  EXPECT_EQ(changes.value()[0].old_value, "120000.0");
  EXPECT_EQ(changes.value()[0].new_value, "500000.0");
  EXPECT_EQ(changes.value()[1].field, "campaign.runs_per_trial");
}

TEST(GrowthChanges, EveryOtherChangeIsRefusedNamingItsField) {
  struct Case {
    const char* field;
    void (*change)(CampaignConfig&);
  };
  const Case cases[] = {
      {"campaign.seed", [](CampaignConfig& c) { c.seed += 1; }},
      {"campaign.name", [](CampaignConfig& c) { c.name = "other"; }},
      {"campaign.regimes", [](CampaignConfig& c) { c.regimes.pop_back(); }},
      {"campaign.initial_distances", [](CampaignConfig& c) { c.initial_distances.back() = 3.5; }},
      {"rules.expected_replacements", [](CampaignConfig& c) { c.expected_replacements = 5; }},
      {"scaffold.ease_steps", [](CampaignConfig& c) { c.scaffold.ease_steps = 20; }},
      {"budget.per_run", [](CampaignConfig& c) { c.budget_per_run = 1000; }},        // smaller
      {"campaign.runs_per_trial", [](CampaignConfig& c) { c.runs_per_trial = 1; }},  // fewer
      {"budget.unit", [](CampaignConfig& c) { c.budget_unit = BudgetUnit::kCpuSeconds; }},
  };
  for (const Case& c : cases) {
    CampaignConfig other = Trials();
    c.change(other);
    auto changes = GrowthChanges(Trials(), other);
    ASSERT_FALSE(changes.ok()) << c.field;
    EXPECT_EQ(changes.status().message().rfind(std::string(c.field) + ":", 0), 0u) << changes.status().message();
  }
  EXPECT_FALSE(GrowthChanges(Trials(), Trials()).ok()) << "no change is no growth";
}

TEST(GrowthChanges, TrialsAppendedAfterTheCampaignsOwnAreAGrowth) {
  CampaignConfig current = Trials();
  current.initial_distances = {0.0, 3.0};
  CampaignConfig grown = current;
  grown.initial_distances = {0.0, 3.0, 1.0, 2.0};
  auto changes = GrowthChanges(current, grown);
  ASSERT_TRUE(changes.ok()) << changes.status().message();
  ASSERT_EQ(changes.value().size(), 1u);
  EXPECT_EQ(changes.value()[0].field, "campaign.initial_distances");
  EXPECT_EQ(changes.value()[0].old_value, "[ 0.0, 3.0 ]");
  EXPECT_EQ(changes.value()[0].new_value, "[ 0.0, 3.0, 1.0, 2.0 ]");
}

TEST(GrowthChanges, TrialsInsertedMovedRemovedOrRepeatedAreRefused) {
  CampaignConfig current = Trials();
  current.initial_distances = {0.0, 3.0};
  const std::vector<std::vector<double>> refused = {
      {1.0, 0.0, 3.0},       // inserted before the campaign's own
      {3.0, 0.0, 1.0},       // moved
      {0.0},                 // removed
      {0.0, 3.0, 3.0},       // a distance the campaign has
      {0.0, 3.0, 1.0, 1.0},  // one added twice
  };
  for (const std::vector<double>& distances : refused) {
    CampaignConfig grown = current;
    grown.initial_distances = distances;
    auto changes = GrowthChanges(current, grown);
    ASSERT_FALSE(changes.ok()) << distances.size();
    EXPECT_EQ(changes.status().message().rfind("campaign.initial_distances:", 0), 0u) << changes.status().message();
  }
  CampaignConfig repeated = current;
  repeated.initial_distances = {0.0, 3.0, 0.0};
  EXPECT_NE(GrowthChanges(current, repeated).status().message().find("already has a trial at 0.0 m"),
            std::string::npos)
      << GrowthChanges(current, repeated).status().message();
}

TEST(GrownRunId, AddedTrialsComeAfterTheCampaignsOwnInEachRegime) {
  CampaignConfig current = Trials();  // 2 regimes, 2 runs per trial
  current.initial_distances = {0.0, 3.0};
  CampaignConfig grown = current;
  grown.initial_distances = {0.0, 3.0, 1.0, 2.0};
  EXPECT_EQ(GrownRunId(current, grown, 0), 0);  // regime I, trial 1, index 0
  EXPECT_EQ(GrownRunId(current, grown, 3), 3);  // regime I, trial 2 (3.0 m), index 1
  EXPECT_EQ(GrownRunId(current, grown, 4), 8);  // regime II, trial 1, index 0: after regime I's 8 runs
  EXPECT_EQ(GrownRunId(current, grown, 7), 11);
}

TEST(GrowthChanges, ACpuSecondsBudgetNeverGrows) {
  CampaignConfig cpu = Trials();
  cpu.budget_unit = BudgetUnit::kCpuSeconds;
  cpu.budget_per_run = 60;
  CampaignConfig more = cpu;
  more.budget_per_run = 120;
  auto changes = GrowthChanges(cpu, more);
  ASSERT_FALSE(changes.ok());
  EXPECT_NE(changes.status().message().find("only a budget in steps"), std::string::npos);
}

TEST(GrownRunId, IdsStayDenseInRegimeTrialIndexOrder) {
  const CampaignConfig current = Trials();  // 2 per trial
  CampaignConfig grown = current;
  grown.runs_per_trial = 5;
  EXPECT_EQ(GrownRunId(current, grown, 0), 0);
  EXPECT_EQ(GrownRunId(current, grown, 1), 1);
  EXPECT_EQ(GrownRunId(current, grown, 2), 5);    // regime I, trial 2, index 0
  EXPECT_EQ(GrownRunId(current, grown, 14), 35);  // regime II, trial 1, index 0
  EXPECT_EQ(GrownRunId(current, grown, 27), 66);  // regime II, trial 7, index 1
}

Variant Named(const std::string& name, std::vector<std::pair<std::string, ChoiceValue>> settings = {}) {
  return Variant{name, std::move(settings)};
}

TEST(GrowthChanges, VariantsMayOnlyBeAppended) {
  CampaignConfig three = Trials();
  three.variants = {Named("default"), Named("sensor", {{"model.back_sensor_x", 0.9}}),
                    Named("ease", {{"scaffold.ease_steps", std::int64_t{100}}})};
  CampaignConfig four = three;
  four.variants.push_back(Named("claw", {{"model.claw_base_z", -0.35}}));
  auto grown = GrowthChanges(three, four);
  ASSERT_TRUE(grown.ok()) << grown.status().message();
  ASSERT_EQ(grown.value().size(), 1u);
  EXPECT_EQ(grown.value()[0].field, "variants");
  EXPECT_EQ(grown.value()[0].new_value, "default, sensor, ease, claw");
  // From a campaign without variants: its runs become the first variant, which must set nothing.
  CampaignConfig named = Trials();
  named.variants = {Named("baseline"), Named("sensor", {{"model.back_sensor_x", 0.9}})};
  EXPECT_TRUE(GrowthChanges(Trials(), named).ok());
  named.variants.front().settings = {{"model.servo_gain", 4.0}};
  EXPECT_FALSE(GrowthChanges(Trials(), named).ok()) << "the first variant of a plain campaign set something";
  // A changed, removed or inserted variant is refused, naming the variants.
  CampaignConfig changed = four;
  changed.variants[1].settings[0].second = 1.0;
  auto refused = GrowthChanges(three, changed);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("variants: default, sensor, ease -> "), std::string::npos)
      << refused.status().message();
  CampaignConfig inserted = three;
  inserted.variants.insert(inserted.variants.begin() + 1, Named("claw"));
  EXPECT_FALSE(GrowthChanges(three, inserted).ok());
  CampaignConfig removed = three;
  removed.variants.pop_back();
  EXPECT_FALSE(GrowthChanges(three, removed).ok());
}

TEST(GrownRunId, AnAddedVariantKeepsEveryRunsPlace) {
  CampaignConfig three = Trials();
  three.variants = {Named("a"), Named("b"), Named("c")};
  CampaignConfig four = three;
  four.variants.push_back(Named("d"));
  four.runs_per_trial = 3;
  for (int id = 0; id < three.total_runs(); ++id) {
    const RunState before = InitialRunState(three, id);
    const RunState after = InitialRunState(four, GrownRunId(three, four, id));
    EXPECT_EQ(std::vector<int>({after.regime, after.trial, after.variant, after.index}),
              std::vector<int>({before.regime, before.trial, before.variant, before.index}))
        << "run " << id;
  }
}

}  // namespace
}  // namespace chainlab
