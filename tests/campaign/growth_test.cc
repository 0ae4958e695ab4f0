// Tests of campaign/growth.h: which config changes are a growth (a larger steps budget, more runs per
// trial), the refusals naming the field, and how run ids map when runs are added.
#include "campaign/growth.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace chainlab
