// Tests of campaign/hill_climber.h: the hill climber and scaffold of the paper's Fig. 2 as the rulings
// read it (shared/paper/rulings.md, "The hill climber and behaviour chaining"), driven with
// synthetic evaluation results: no simulation. (Budgets and phase names: hill_climber_budget_test.cc.)
#include "campaign/hill_climber.h"

#include <gtest/gtest.h>

#include <optional>
#include <set>
#include <string>

#include "campaign/campaign_config.h"
#include "common/genome.h"
#include "common/mutation.h"
#include "common/rng.h"
#include "tests/campaign/hill_climber_test_util.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::DifferingGenes;
using testing::SameGenome;
using namespace hill_climber_testing;

// Fixture: one run of the small campaign, with helpers that evaluate-and-apply in one call.
class HillClimber : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = SmallConfig();
    state_ = InitialRunState(config_, 0);
  }

  PendingEvaluation Next() {
    std::optional<PendingEvaluation> p = NextEvaluation(config_, state_);
    EXPECT_TRUE(p.has_value()) << "the run has no next evaluation (phase " << RunPhaseName(state_.phase) << ")";
    return p ? *p : PendingEvaluation{};
  }
  Transition Step(const EvaluationResult& result) { return Step(result, nullptr); }
  Transition Step(const EvaluationResult& result, PendingEvaluation* evaluated) {
    PendingEvaluation p = Next();
    if (evaluated) *evaluated = p;
    return Apply(config_, state_, p, result);
  }
  // Past the initial evaluation, with the parent at `fitness`.
  void StartWithParent(double fitness) {
    Step(Outcome(fitness));
    ASSERT_EQ(state_.phase, RunPhase::kChild);
  }

  CampaignConfig config_;
  RunState state_;
};

TEST(HillClimberConfig, SmallConfigIsWhatTheTestsAssume) {
  const CampaignConfig c = SmallConfig();
  EXPECT_EQ(c.total_runs(), 1);
  EXPECT_EQ(c.scaffold.failure_generations, 3);
  EXPECT_EQ(c.scaffold.ease_steps, 10);
  EXPECT_EQ(c.scaffold.harden_distance, 0.01);
  EXPECT_EQ(c.scaffold.initial_steps, 100);
}

TEST_F(HillClimber, InitialStateIsAtTheTrialsDistanceWithInitialSteps) {
  EXPECT_EQ(state_.phase, RunPhase::kInitial);
  EXPECT_EQ(state_.morphology, Morphology::kQuadruped);
  EXPECT_EQ(state_.target_distance, 0.0);
  EXPECT_EQ(state_.evaluation_steps, 100);
  EXPECT_EQ(state_.generation, 0);
  EXPECT_EQ(state_.evaluations, 0);
  EXPECT_EQ(state_.lineage_length, 0);
  EXPECT_EQ(state_.parent.size(), 209u);
}

TEST(HillClimberRunIds, RunIdsMapToRegimeTrialAndIndexInThatOrder) {
  auto config = ParseCampaignConfig(PresetText("trials"), "trials");
  ASSERT_TRUE(config.ok());
  const CampaignConfig& c = config.value();  // 2 regimes x 7 trials x 2 runs
  const RunState last_quadruped = InitialRunState(c, 13);
  EXPECT_EQ(last_quadruped.regime, 0);
  EXPECT_EQ(last_quadruped.trial, 6);
  EXPECT_EQ(last_quadruped.index, 1);
  EXPECT_EQ(last_quadruped.initial_distance, 3.0);
  EXPECT_EQ(last_quadruped.target_distance, 3.0);
  const RunState first_hexapod = InitialRunState(c, 14);
  EXPECT_EQ(first_hexapod.regime, 1);
  EXPECT_EQ(first_hexapod.morphology, Morphology::kHexapod);
  EXPECT_EQ(first_hexapod.trial, 0);
  EXPECT_EQ(first_hexapod.index, 0);
  EXPECT_EQ(first_hexapod.parent.size(), 345u);
  const RunState r = InitialRunState(c, 17);
  EXPECT_EQ(r.trial, 1);
  EXPECT_EQ(r.index, 1);
  EXPECT_EQ(r.initial_distance, 0.5);
}

TEST_F(HillClimber, InitialEvaluationIsARandomGenomeAtTheInitialDistanceFor100Steps) {
  const PendingEvaluation p = Next();
  EXPECT_EQ(p.ordinal, 0);
  EXPECT_EQ(p.target_distance, 0.0);
  EXPECT_EQ(p.steps, 100);
  ASSERT_EQ(p.genome.size(), 209u);
  EXPECT_TRUE(
      ValidateGenome(p.genome, GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kStandard), config_.rules.ranges)
          .ok());
  // Drawn from DeriveSeed(seed, run, 0, random-genome) (docs/config.md, "Seeding").
  Rng rng(DeriveSeed(config_.seed, 0, 0, SeedPurpose::kRandomGenome));
  EXPECT_TRUE(SameGenome(p.genome, RandomGenome(p.genome.shape(), config_.rules.ranges, rng)));
  EXPECT_EQ(p.seed, DeriveSeed(config_.seed, 0, 0, SeedPurpose::kEvaluation));
  for (int count : p.replacements) EXPECT_EQ(count, 0);
}

TEST(HillClimberDeterminism, InitialGenomeDependsOnSeedAndRunOnly) {
  const CampaignConfig config = SmallConfig(2);
  RunState a = InitialRunState(config, 0);
  RunState b = InitialRunState(config, 0);
  RunState other_run = InitialRunState(config, 1);
  const auto pa = NextEvaluation(config, a);
  const auto pb = NextEvaluation(config, b);
  const auto po = NextEvaluation(config, other_run);
  ASSERT_TRUE(pa && pb && po);
  EXPECT_TRUE(SameGenome(pa->genome, pb->genome));
  EXPECT_EQ(pa->seed, pb->seed);
  EXPECT_GT(DifferingGenes(pa->genome, po->genome), 200);
  EXPECT_NE(pa->seed, po->seed);

  CampaignConfig reseeded = config;
  reseeded.seed = config.seed + 1;
  RunState c = InitialRunState(reseeded, 0);
  const auto pc = NextEvaluation(reseeded, c);
  ASSERT_TRUE(pc);
  EXPECT_GT(DifferingGenes(pa->genome, pc->genome), 200);
}

TEST_F(HillClimber, InitialResultAdoptsTheParentAsLineageEntryZero) {
  PendingEvaluation p;
  const Transition t = Step(Outcome(0.3, false, 100, 0.25), &p);
  EXPECT_EQ(state_.phase, RunPhase::kChild);
  ASSERT_TRUE(t.adopted.has_value());
  EXPECT_EQ(t.adopted->ordinal, 0);
  EXPECT_EQ(t.adopted->generation, 0);
  EXPECT_EQ(t.adopted->fitness, 0.3);
  EXPECT_EQ(t.adopted->target_distance, 0.0);
  EXPECT_EQ(t.adopted->evaluation_steps, 100);
  EXPECT_EQ(t.adopted->steps_spent, 100);
  EXPECT_EQ(t.adopted->cpu_seconds_spent, 0.25);
  EXPECT_TRUE(t.scaffold.empty());
  EXPECT_FALSE(t.success.has_value());
  EXPECT_FALSE(t.reevaluated);
  EXPECT_EQ(state_.lineage_length, 1);
  EXPECT_EQ(state_.parent_fitness, 0.3);
  EXPECT_TRUE(SameGenome(state_.parent, p.genome));
  EXPECT_EQ(state_.evaluations, 1);
  EXPECT_EQ(state_.generation, 0);  // the initial evaluation is not a generation
  EXPECT_EQ(state_.steps_spent, 100);
  EXPECT_EQ(state_.cpu_seconds_spent, 0.25);
}

TEST_F(HillClimber, ChildIsTheParentWithExactlyItsReplacementsChanged) {
  StartWithParent(0.5);
  const Genome parent = state_.parent;
  const PendingEvaluation child = Next();
  const int total = child.replacements[0] + child.replacements[1] + child.replacements[2] + child.replacements[3];
  EXPECT_GE(total, 1);
  EXPECT_EQ(DifferingGenes(child.genome, parent), total);
  EXPECT_EQ(child.target_distance, state_.target_distance);
  EXPECT_EQ(child.steps, state_.evaluation_steps);
  // Per group too.
  std::array<int, kGeneGroupCount> changed{};
  for (std::size_t i = 0; i < parent.size(); ++i) {
    if (child.genome.genes()[i] != parent.genes()[i]) ++changed[static_cast<int>(parent.shape().GroupOf(i))];
  }
  EXPECT_EQ(changed, child.replacements);
  // The child of generation 1: Mutate(parent, DeriveSeed(seed, run, 1, mutation)).
  Rng rng(DeriveSeed(config_.seed, 0, 1, SeedPurpose::kMutation));
  const Mutation m = Mutate(parent, config_.rules.ranges, config_.expected_replacements, rng);
  EXPECT_TRUE(SameGenome(child.genome, m.child));
  EXPECT_EQ(child.replacements, m.replacements);
}

TEST_F(HillClimber, ChildAtLeastAsFitAsTheParentIsAdopted) {
  StartWithParent(0.5);
  PendingEvaluation equal;
  const Transition t = Step(Outcome(0.5), &equal);  // equal counts as adopted
  ASSERT_TRUE(t.adopted.has_value());
  EXPECT_EQ(t.adopted->ordinal, 1);
  EXPECT_EQ(t.adopted->generation, 1);
  EXPECT_EQ(t.adopted->replacements, equal.replacements);
  EXPECT_TRUE(SameGenome(state_.parent, equal.genome));
  EXPECT_EQ(state_.lineage_length, 2);

  PendingEvaluation better;
  const Transition t2 = Step(Outcome(0.7), &better);
  ASSERT_TRUE(t2.adopted.has_value());
  EXPECT_EQ(t2.adopted->ordinal, 2);
  EXPECT_EQ(state_.parent_fitness, 0.7);
  EXPECT_TRUE(SameGenome(state_.parent, better.genome));
  EXPECT_EQ(state_.phase, RunPhase::kChild);
}

TEST_F(HillClimber, WorseChildIsDiscarded) {
  StartWithParent(0.5);
  const Genome parent = state_.parent;
  const Transition t = Step(Outcome(0.4999));
  EXPECT_FALSE(t.adopted.has_value());
  EXPECT_TRUE(SameGenome(state_.parent, parent));
  EXPECT_EQ(state_.parent_fitness, 0.5);
  EXPECT_EQ(state_.lineage_length, 1);
  EXPECT_EQ(state_.generation, 1);
  EXPECT_EQ(state_.generations_since_event, 1);
  EXPECT_EQ(state_.phase, RunPhase::kChild);
  // The next child is a fresh mutation of the same parent (generation 2's draws).
  const PendingEvaluation next = Next();
  Rng rng(DeriveSeed(config_.seed, 0, 2, SeedPurpose::kMutation));
  EXPECT_TRUE(SameGenome(next.genome, Mutate(parent, config_.rules.ranges, config_.expected_replacements, rng).child));
}

TEST_F(HillClimber, ChildThatSucceedsButIsWorseDoesNotHarden) {
  StartWithParent(1.5);
  const Transition t = Step(Outcome(1.2, true));
  EXPECT_FALSE(t.adopted.has_value());
  EXPECT_TRUE(t.scaffold.empty());
  EXPECT_FALSE(t.success.has_value());
  EXPECT_EQ(state_.target_distance, 0.0);
  EXPECT_EQ(state_.phase, RunPhase::kChild);
}

TEST_F(HillClimber, FailureAfterThreeGenerationsEasesAndReevaluatesTheParent) {
  StartWithParent(0.5);
  Step(Outcome(0.1));
  Step(Outcome(0.2));
  EXPECT_EQ(state_.generations_since_event, 2);
  EXPECT_EQ(state_.evaluation_steps, 100);
  const Transition t = Step(Outcome(0.3));  // third generation without success
  ASSERT_EQ(t.scaffold.size(), 1u);
  const ScaffoldEvent& e = t.scaffold[0];
  EXPECT_EQ(e.kind, ScaffoldEvent::kEase);
  EXPECT_EQ(e.generation, 3);
  EXPECT_EQ(e.steps_before, 100);
  EXPECT_EQ(e.steps_after, 110);
  EXPECT_EQ(e.distance_before, 0.0);
  EXPECT_EQ(e.distance_after, 0.0);
  EXPECT_EQ(e.parent_fitness, 0.5);
  EXPECT_EQ(state_.evaluation_steps, 110);
  EXPECT_EQ(state_.generations_since_event, 0);
  EXPECT_EQ(state_.easings, 1);
  EXPECT_EQ(state_.phase, RunPhase::kReevaluate);

  const Genome parent = state_.parent;
  const PendingEvaluation re = Next();
  EXPECT_TRUE(SameGenome(re.genome, parent));
  EXPECT_EQ(re.steps, 110);
  EXPECT_EQ(re.target_distance, 0.0);
  for (int count : re.replacements) EXPECT_EQ(count, 0);
  const Transition rt = Apply(config_, state_, re, Outcome(0.45, false, 110));
  EXPECT_TRUE(rt.reevaluated);
  EXPECT_FALSE(rt.adopted.has_value());
  EXPECT_EQ(state_.parent_fitness, 0.45);  // replaced, even though lower
  EXPECT_EQ(state_.phase, RunPhase::kChild);
  EXPECT_EQ(state_.generation, 3);  // a re-evaluation is not a generation
  EXPECT_EQ(state_.evaluations, 5);
  EXPECT_EQ(state_.steps_spent, 510);
}

TEST_F(HillClimber, AdoptionDoesNotResetTheFailureCount) {
  StartWithParent(0.1);
  Step(Outcome(0.2));
  Step(Outcome(0.3));
  const Transition t = Step(Outcome(0.4));  // adopted, but still the third generation without success
  ASSERT_TRUE(t.adopted.has_value());
  ASSERT_EQ(t.scaffold.size(), 1u);
  EXPECT_EQ(t.scaffold[0].kind, ScaffoldEvent::kEase);
  EXPECT_EQ(t.scaffold[0].parent_fitness, 0.4);
  EXPECT_EQ(state_.phase, RunPhase::kReevaluate);
}

TEST_F(HillClimber, AdoptedSuccessfulChildHardensAndIsReevaluated) {
  StartWithParent(0.8);
  PendingEvaluation child;
  const Transition t = Step(Outcome(1.9, true), &child);
  ASSERT_TRUE(t.adopted.has_value());
  ASSERT_EQ(t.scaffold.size(), 1u);
  EXPECT_EQ(t.scaffold[0].kind, ScaffoldEvent::kHarden);
  EXPECT_EQ(t.scaffold[0].distance_before, 0.0);
  EXPECT_EQ(t.scaffold[0].distance_after, 0.01);
  EXPECT_EQ(t.scaffold[0].steps_before, 100);
  EXPECT_EQ(t.scaffold[0].steps_after, 100);
  ASSERT_TRUE(t.success.has_value());
  EXPECT_EQ(t.success->target_distance, 0.0);  // the distance at which it succeeded
  EXPECT_EQ(t.success->generation, 1);
  EXPECT_EQ(t.success->evaluation_steps, 100);
  EXPECT_EQ(t.success->fitness, 1.9);
  EXPECT_EQ(t.success->first_success_step, 50);
  EXPECT_TRUE(SameGenome(t.success->genome, child.genome));
  EXPECT_EQ(state_.target_distance, 0.01);
  EXPECT_EQ(state_.successes, 1);
  EXPECT_EQ(state_.generations_since_event, 0);
  EXPECT_EQ(state_.phase, RunPhase::kReevaluate);
  const PendingEvaluation re = Next();
  EXPECT_TRUE(SameGenome(re.genome, child.genome));
  EXPECT_EQ(re.target_distance, 0.01);
}

TEST_F(HillClimber, KeepsHardeningWhileReevaluationsSucceed) {
  StartWithParent(0.8);
  Step(Outcome(1.9, true));
  ASSERT_EQ(state_.target_distance, 0.01);
  const Genome parent = state_.parent;
  double expected = 0.01;
  for (int i = 0; i < 5; ++i) {
    SCOPED_TRACE(i);
    PendingEvaluation re;
    const Transition t = Step(Outcome(1.8 - 0.01 * i, true), &re);
    EXPECT_TRUE(SameGenome(re.genome, parent));
    EXPECT_EQ(re.target_distance, expected);
    EXPECT_TRUE(t.reevaluated);
    ASSERT_EQ(t.scaffold.size(), 1u);
    EXPECT_EQ(t.scaffold[0].kind, ScaffoldEvent::kHarden);
    EXPECT_EQ(t.scaffold[0].distance_before, expected);
    ASSERT_TRUE(t.success.has_value());
    EXPECT_EQ(t.success->target_distance, expected);
    EXPECT_TRUE(SameGenome(t.success->genome, parent));
    expected += 0.01;
    EXPECT_EQ(t.scaffold[0].distance_after, expected);
    EXPECT_EQ(state_.target_distance, expected);
    EXPECT_EQ(state_.parent_fitness, 1.8 - 0.01 * i);
    EXPECT_EQ(state_.phase, RunPhase::kReevaluate);
  }
  EXPECT_EQ(state_.successes, 6);
  EXPECT_NEAR(state_.target_distance, 0.06, 1e-12);
  EXPECT_EQ(state_.generation, 1);

  // A failed re-evaluation goes back to children, with the parent's fitness replaced.
  const Transition t = Step(Outcome(0.9));
  EXPECT_TRUE(t.reevaluated);
  EXPECT_TRUE(t.scaffold.empty());
  EXPECT_FALSE(t.success.has_value());
  EXPECT_EQ(state_.parent_fitness, 0.9);
  EXPECT_EQ(state_.phase, RunPhase::kChild);
  EXPECT_NEAR(state_.target_distance, 0.06, 1e-12);
  const PendingEvaluation child = Next();
  EXPECT_GE(DifferingGenes(child.genome, parent), 1);
}

TEST_F(HillClimber, SuccessfulInitialParentHardensBeforeAnyChild) {
  PendingEvaluation initial;
  const Transition t = Step(Outcome(1.95, true), &initial);
  ASSERT_TRUE(t.adopted.has_value());
  ASSERT_TRUE(t.success.has_value());
  EXPECT_EQ(t.success->generation, 0);
  EXPECT_EQ(t.success->target_distance, 0.0);
  EXPECT_EQ(state_.target_distance, 0.01);
  EXPECT_EQ(state_.phase, RunPhase::kReevaluate);
  EXPECT_TRUE(SameGenome(Next().genome, initial.genome));
}

TEST_F(HillClimber, FailureIsCheckedBeforeSuccess) {
  StartWithParent(0.5);
  Step(Outcome(0.1));
  Step(Outcome(0.2));
  PendingEvaluation child;
  const Transition t = Step(Outcome(1.7, true), &child);  // third generation: adopted and successful
  ASSERT_TRUE(t.adopted.has_value());
  ASSERT_EQ(t.scaffold.size(), 1u);
  EXPECT_EQ(t.scaffold[0].kind, ScaffoldEvent::kEase);
  EXPECT_FALSE(t.success.has_value());
  EXPECT_EQ(state_.target_distance, 0.0);
  EXPECT_EQ(state_.evaluation_steps, 110);
  EXPECT_EQ(state_.successes, 0);
  EXPECT_EQ(state_.phase, RunPhase::kReevaluate);
  // The eased parent (the successful child) is re-evaluated, and its success there hardens.
  PendingEvaluation re;
  const Transition rt = Step(Outcome(1.6, true, 110), &re);
  EXPECT_TRUE(SameGenome(re.genome, child.genome));
  EXPECT_EQ(re.steps, 110);
  ASSERT_EQ(rt.scaffold.size(), 1u);
  EXPECT_EQ(rt.scaffold[0].kind, ScaffoldEvent::kHarden);
  ASSERT_TRUE(rt.success.has_value());
  EXPECT_EQ(rt.success->evaluation_steps, 110);
  EXPECT_EQ(state_.target_distance, 0.01);
}

TEST_F(HillClimber, HardeningRestartsTheFailureCount) {
  StartWithParent(0.5);
  Step(Outcome(0.1));
  Step(Outcome(1.5, true));  // generation 2: adopted success, harden
  ASSERT_EQ(state_.generations_since_event, 0);
  Step(Outcome(0.5));  // the re-evaluation fails
  ASSERT_EQ(state_.phase, RunPhase::kChild);
  Step(Outcome(0.1));
  Step(Outcome(0.1));
  EXPECT_EQ(state_.phase, RunPhase::kChild);  // only 2 generations since the success
  EXPECT_EQ(state_.easings, 0);
  const Transition t = Step(Outcome(0.1));
  ASSERT_EQ(t.scaffold.size(), 1u);
  EXPECT_EQ(t.scaffold[0].kind, ScaffoldEvent::kEase);
}

TEST_F(HillClimber, NextEvaluationIsIdempotent) {
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE(i);
    const RunState before = state_;
    const PendingEvaluation a = Next();
    const PendingEvaluation b = Next();
    EXPECT_TRUE(SameGenome(a.genome, b.genome));
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.ordinal, b.ordinal);
    EXPECT_EQ(a.replacements, b.replacements);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.target_distance, b.target_distance);
    EXPECT_EQ(state_.phase, before.phase);
    EXPECT_EQ(state_.evaluations, before.evaluations);
    Apply(config_, state_, a, Outcome(i == 2 ? 1.5 : 0.1 * i, i == 2));
  }
}

TEST_F(HillClimber, EvaluationSeedsDifferPerOrdinal) {
  std::set<std::uint64_t> seeds;
  for (int i = 0; i < 20; ++i) {
    PendingEvaluation p;
    Step(Outcome(0.01 * i, i % 5 == 4), &p);  // children, re-evaluations, easings
    EXPECT_EQ(p.ordinal, i);
    EXPECT_EQ(p.seed, DeriveSeed(config_.seed, 0, static_cast<std::uint64_t>(i), SeedPurpose::kEvaluation));
    seeds.insert(p.seed);
  }
  EXPECT_EQ(seeds.size(), 20u);
}

TEST(HillClimberDeterminism, SameResultsGiveTheSameLineage) {
  const CampaignConfig config = SmallConfig();
  RunState a = InitialRunState(config, 0);
  RunState b = InitialRunState(config, 0);
  for (int i = 0; i < 40; ++i) {
    const auto pa = NextEvaluation(config, a);
    const auto pb = NextEvaluation(config, b);
    ASSERT_TRUE(pa && pb);
    ASSERT_TRUE(SameGenome(pa->genome, pb->genome)) << "evaluation " << i;
    const EvaluationResult r = Outcome((i * 37 % 11) / 10.0, i % 7 == 3);
    Apply(config, a, *pa, r);
    Apply(config, b, *pb, r);
  }
  EXPECT_TRUE(SameGenome(a.parent, b.parent));
  EXPECT_EQ(a.target_distance, b.target_distance);
  EXPECT_EQ(a.lineage_length, b.lineage_length);
}

TEST(FinishRun, KeepsThePhaseTheRunStoppedInAndIsIdempotent) {
  RunState s;
  s.phase = RunPhase::kReevaluate;
  FinishRun(s);
  EXPECT_EQ(s.phase, RunPhase::kDone);
  EXPECT_EQ(s.resume_phase, RunPhase::kReevaluate);
  FinishRun(s);
  EXPECT_EQ(s.resume_phase, RunPhase::kReevaluate) << "finishing a done run again must not lose its phase";
}

}  // namespace
}  // namespace chainlab
