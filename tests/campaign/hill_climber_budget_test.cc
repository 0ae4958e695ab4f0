// Tests of campaign/hill_climber.h: when a run's budget (steps or CPU seconds) ends it, and the
// phase names the store writes and reads back.
#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "campaign/campaign_config.h"
#include "campaign/hill_climber.h"
#include "tests/campaign/hill_climber_test_util.h"

namespace chainlab {
namespace {

using namespace hill_climber_testing;

TEST(HillClimberBudget, StepsBudgetEndsTheRunOnceSpent) {
  // Budget 250, evaluations of 100 steps: the check is made before each evaluation ("a run is done
  // when it has spent this much", docs/config.md), so the third evaluation still starts (200 < 250)
  // and overshoots; the fourth request finds 300 >= 250 and ends the run.
  const CampaignConfig config = SmallConfig(1, 250);
  RunState s = InitialRunState(config, 0);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const auto p = NextEvaluation(config, s);
    ASSERT_TRUE(p.has_value());
    EXPECT_NE(s.phase, RunPhase::kDone);
    Apply(config, s, *p, Outcome(0.1));
  }
  EXPECT_EQ(s.steps_spent, 300);
  EXPECT_TRUE(BudgetSpent(config, s));
  EXPECT_FALSE(NextEvaluation(config, s).has_value());
  EXPECT_EQ(s.phase, RunPhase::kDone);
  EXPECT_FALSE(NextEvaluation(config, s).has_value());  // and stays done
  EXPECT_EQ(s.phase, RunPhase::kDone);
}

TEST(HillClimberBudget, ExactlySpentBudgetEndsTheRunAtTheThirdRequest) {
  const CampaignConfig config = SmallConfig(1, 200);
  RunState s = InitialRunState(config, 0);
  for (int i = 0; i < 2; ++i) {
    const auto p = NextEvaluation(config, s);
    ASSERT_TRUE(p.has_value());
    Apply(config, s, *p, Outcome(0.1));
  }
  EXPECT_FALSE(NextEvaluation(config, s).has_value());
  EXPECT_EQ(s.phase, RunPhase::kDone);
}

TEST(HillClimberBudget, BudgetCountsStepsSimulatedNotStepsAsked) {
  // An early-stopped evaluation spends only the steps it simulated.
  const CampaignConfig config = SmallConfig(1, 250);
  RunState s = InitialRunState(config, 0);
  for (int i = 0; i < 4; ++i) {
    const auto p = NextEvaluation(config, s);
    ASSERT_TRUE(p.has_value()) << i;
    EXPECT_EQ(p->steps, 100);
    Apply(config, s, *p, Outcome(0.1, false, 60));
  }
  EXPECT_EQ(s.steps_spent, 240);
  EXPECT_TRUE(NextEvaluation(config, s).has_value());
}

TEST(HillClimberBudget, CpuSecondsBudgetCountsTheWorkersCpuTime) {
  const CampaignConfig config = SmallConfig(1, 1.0, 3, "cpu_seconds");
  RunState s = InitialRunState(config, 0);
  int evaluations = 0;
  while (auto p = NextEvaluation(config, s)) {
    Apply(config, s, *p, Outcome(0.1, false, 100, 0.3));
    ASSERT_LT(++evaluations, 100);
  }
  EXPECT_EQ(evaluations, 4);  // 0.9 < 1.0 before the fourth
  EXPECT_EQ(s.phase, RunPhase::kDone);
  EXPECT_EQ(s.steps_spent, 400);
}

TEST(HillClimberNames, PhaseNames) {
  EXPECT_EQ(RunPhaseName(RunPhase::kInitial), "initial");
  EXPECT_EQ(RunPhaseName(RunPhase::kChild), "child");
  EXPECT_EQ(RunPhaseName(RunPhase::kReevaluate), "reevaluate");
  EXPECT_EQ(RunPhaseName(RunPhase::kDone), "done");
}

TEST(HillClimberNames, EveryPhaseNameParsesBackAndNothingElseDoes) {
  for (RunPhase phase : {RunPhase::kInitial, RunPhase::kChild, RunPhase::kReevaluate, RunPhase::kDone}) {
    auto parsed = ParseRunPhase(RunPhaseName(phase));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(parsed.value(), phase);
  }
  for (const char* bad : {"", "Done", "finished", "done "}) {
    auto parsed = ParseRunPhase(bad);
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_NE(parsed.status().message().find(std::string("'") + bad + "'"), std::string::npos);
  }
}

}  // namespace
}  // namespace chainlab
