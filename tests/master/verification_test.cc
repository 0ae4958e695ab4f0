// Tests of master/verification.h and of verification in master/run_pipeline.h: which results need a
// second answer, how answers decide, and that a run whose answers come from a liar among honest
// workers makes exactly the transitions of the sequential climber with honest results.
#include "master/verification.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "campaign/campaign_config.h"
#include "common/fnv_hash.h"
#include "master/run_pipeline.h"
#include "tests/campaign/test_campaign.h"

namespace chainlab {
namespace {

using testing::OneTrialCampaign;
using testing::Outcome;

CampaignConfig Config(double budget = 1e12) {
  return OneTrialCampaign({.name = "verify", .seed = 3, .budget = budget, .scaffold = "failure_generations = 9"});
}

TEST(NeedsVerification, AdoptedConfirmsWhatReachesTheLineageAndNothingElse) {
  RunState s;
  s.phase = RunPhase::kInitial;
  EXPECT_TRUE(NeedsVerification(VerifyPolicy::kAdopted, s, Outcome(0.1)));
  s.phase = RunPhase::kReevaluate;
  EXPECT_TRUE(NeedsVerification(VerifyPolicy::kAdopted, s, Outcome(0.1)));
  s.phase = RunPhase::kChild;
  s.parent_fitness = 0.5;
  EXPECT_FALSE(NeedsVerification(VerifyPolicy::kAdopted, s, Outcome(0.4))) << "rejected on its own word";
  EXPECT_TRUE(NeedsVerification(VerifyPolicy::kAdopted, s, Outcome(0.5))) << "adopted (>=)";
  EXPECT_TRUE(NeedsVerification(VerifyPolicy::kAdopted, s, Outcome(1.9, true)));
  EXPECT_FALSE(NeedsVerification(VerifyPolicy::kNone, s, Outcome(1.9, true)));
  EXPECT_TRUE(NeedsVerification(VerifyPolicy::kAll, s, Outcome(0.01)));
}

TEST(SameAnswer, IsBitIdenticalInWhatTheRunReads) {
  EvaluationResult a = Outcome(0.3), b = Outcome(0.3);
  b.cpu_seconds = 9;  // not read by any decision
  b.displacement = 1;
  EXPECT_TRUE(SameAnswer(a, b));
  b.fitness = std::nextafter(0.3, 1.0);
  EXPECT_FALSE(SameAnswer(a, b));
  b = a;
  b.steps_simulated = 99;
  EXPECT_FALSE(SameAnswer(a, b));
  EXPECT_FALSE(SameAnswer(Outcome(1.9, true), Outcome(1.9, false)));
}

TEST(Decide, TwoWorkersAgreeingDecideAndTheOtherDisagreed) {
  const Verdict one = Decide({{WorkerId("a"), Outcome(0.3)}});
  EXPECT_FALSE(one.agreed);
  const Verdict mismatch = Decide({{WorkerId("a"), Outcome(0.3)}, {WorkerId("b"), Outcome(0.9)}});
  EXPECT_FALSE(mismatch.agreed) << "one against one decides nothing";
  const Verdict third =
      Decide({{WorkerId("a"), Outcome(0.3)}, {WorkerId("b"), Outcome(0.9)}, {WorkerId("c"), Outcome(0.3)}});
  ASSERT_TRUE(third.agreed);
  EXPECT_EQ(*third.agreed, 0u);
  EXPECT_EQ(third.agreeing, (std::vector<WorkerId>{WorkerId("a"), WorkerId("c")}));
  EXPECT_EQ(third.disagreeing, (std::vector<WorkerId>{WorkerId("b")}));
}

TEST(Decide, OneWorkerTwiceDecidesOnlyWhenItIsAlone) {
  EXPECT_FALSE(Decide({{WorkerId("a"), Outcome(0.3)}, {WorkerId("a"), Outcome(0.3)}}).decided());
  const Verdict alone = Decide({{WorkerId("a"), Outcome(0.3)}, {WorkerId("a"), Outcome(0.3), true}});
  ASSERT_TRUE(alone.agreed);
  EXPECT_EQ(alone.kind, Verdict::Kind::kSelfConfirmed);
  EXPECT_TRUE(alone.disagreeing.empty());
  const Verdict flaky = Decide({{WorkerId("a"), Outcome(0.3)}, {WorkerId("a"), Outcome(0.4), true}});
  EXPECT_FALSE(flaky.agreed);
  EXPECT_EQ(flaky.disagreeing, (std::vector<WorkerId>{WorkerId("a")})) << "a worker contradicting itself";
}

// An answer as the scheduler makes it: who, from which machine, with which key.
Answer From(const std::string& worker, const std::string& machine, const std::string& key, double fitness,
            bool lone = false) {
  Answer a{WorkerId(worker), Outcome(fitness), lone, Machine(machine), PublicKey(key)};
  return a;
}

TEST(Decide, WorkersOfOneAddressAreOneMachineWhateverTheyCallThemselves) {
  // Two connections of one program, one key, two host names: the same machine.
  const Verdict same = Decide({From("rack1-node07", "10.0.0.9", "K", 1.9), From("rack4-node31", "10.0.0.9", "K", 1.9)});
  EXPECT_FALSE(same.decided()) << "two connections of one machine confirmed each other";
  // Every loopback worker is the machine "local": two local workers never confirm each other unless lone.
  EXPECT_FALSE(Decide({From("a", "local", "", 0.3), From("b", "local", "", 0.3)}).decided());
  const Verdict lone = Decide({From("a", "local", "", 0.3), From("b", "local", "", 0.3, true)});
  EXPECT_EQ(lone.kind, Verdict::Kind::kSelfConfirmed);
  // Two addresses do confirm.
  EXPECT_EQ(Decide({From("a", "10.0.0.1", "K", 0.3), From("b", "10.0.0.2", "K", 0.3)}).kind,
            Verdict::Kind::kConfirmed)
      << "one key shared by a cluster: the address tells the machines apart";
}

TEST(Decide, WhereKeysNameMachinesOneKeyOnTwoAddressesIsOneParty) {
  const std::vector<Answer> answers = {From("a", "10.0.0.1", "K", 0.3), From("b", "10.0.0.2", "K", 0.3)};
  EXPECT_FALSE(Decide(answers, {.keys_name_machines = true}).decided());
  EXPECT_EQ(Decide({From("a", "10.0.0.1", "K", 0.3), From("b", "10.0.0.2", "L", 0.3)}, {.keys_name_machines = true}).kind,
            Verdict::Kind::kConfirmed);
}

TEST(Decide, AOneToOneSplitDecidesNothingAndCutsNobodyOff) {
  const Verdict split = Decide({From("liar", "10.0.0.9", "", 1.9), From("honest", "10.0.0.1", "", 0.3)});
  EXPECT_FALSE(split.decided());
  EXPECT_TRUE(split.disputed);
  EXPECT_TRUE(split.disagreeing.empty());
  // The liar asked again while alone: its repeated lie still decides nothing (the answer is disputed).
  const Verdict again = Decide(
      {From("liar", "10.0.0.9", "", 1.9), From("honest", "10.0.0.1", "", 0.3), From("liar", "10.0.0.9", "", 1.9, true)});
  EXPECT_FALSE(again.decided()) << "a disputed answer confirmed by the worker that gave it";
  EXPECT_TRUE(again.disagreeing.empty());
  // A third machine decides, and only then is the liar cut off.
  const Verdict third = Decide(
      {From("liar", "10.0.0.9", "", 1.9), From("honest", "10.0.0.1", "", 0.3), From("other", "10.0.0.2", "", 0.3)});
  EXPECT_EQ(third.kind, Verdict::Kind::kConfirmed);
  EXPECT_EQ(third.disagreeing, (std::vector<WorkerId>{WorkerId("liar")}));
  EXPECT_EQ(third.agreeing, (std::vector<WorkerId>{WorkerId("honest"), WorkerId("other")}));
}

TEST(Decide, AKeyFromOneMachineThatContradictsItselfIsCutOffUnderAnyName) {
  const Verdict v = Decide({From("rack1", "10.0.0.9", "K", 0.31), From("rack4", "10.0.0.9", "K", 0.32),
                            From("honest", "10.0.0.1", "L", 0.5)});
  EXPECT_FALSE(v.decided());
  EXPECT_EQ(v.disagreeing, (std::vector<WorkerId>{WorkerId("rack1"), WorkerId("rack4")}));
}

TEST(Decide, ALoneMachinesProcessesOutvoteOneBadLocalEvaluator) {
  const Verdict v = Decide({From("bad", "local", "", 0.9), From("good-1", "local", "", 0.3, true),
                            From("good-2", "local", "", 0.3, true)});
  EXPECT_EQ(v.kind, Verdict::Kind::kSelfConfirmed);
  EXPECT_EQ(v.disagreeing, (std::vector<WorkerId>{WorkerId("bad")}));
  // Not when another machine took part: then only machines decide.
  EXPECT_FALSE(Decide({From("bad", "10.0.0.9", "", 0.9), From("good-1", "10.0.0.1", "", 0.3),
                       From("good-2", "10.0.0.1", "", 0.3, true)})
                   .decided());
}

TEST(Decide, AnswersThatNeverAgreeAreSetAsideNotFatal) {
  const Verdict v = Decide({From("a", "10.0.0.1", "", 0.1), From("b", "10.0.0.2", "", 0.2),
                            From("c", "10.0.0.3", "", 0.3), From("d", "10.0.0.4", "", 0.4)});
  EXPECT_EQ(v.kind, Verdict::Kind::kSetAside);
  EXPECT_TRUE(v.disagreeing.empty());
  // Two pairs of machines agreeing on two answers decide nothing either.
  EXPECT_FALSE(Decide({From("a", "10.0.0.1", "", 0.1), From("b", "10.0.0.2", "", 0.1), From("c", "10.0.0.3", "", 0.3),
                       From("d", "10.0.0.4", "", 0.3)})
                   .decided());
}

TEST(SpotChecked, PicksTheSameEvaluationsForASeedAndAboutTheFraction) {
  int picked = 0;
  for (std::uint64_t id = 1; id <= 20000; ++id) {
    const bool p = SpotChecked(1729, id, 0.02);
    EXPECT_EQ(p, SpotChecked(1729, id, 0.02));
    picked += p;
  }
  EXPECT_NEAR(picked, 400, 80);
  int other_seed_differs = 0;
  for (std::uint64_t id = 1; id <= 2000; ++id) other_seed_differs += SpotChecked(1729, id, 0.5) != SpotChecked(7, id, 0.5);
  EXPECT_GT(other_seed_differs, 500);
  EXPECT_FALSE(SpotChecked(1729, 5, 0.0));
  EXPECT_TRUE(SpotChecked(1729, 5, 1.0));
}

// A spot-checked rejected child waits for its confirmation like an adoption; with the sample 0 it
// is applied on its own word (the test below).
TEST(RunPipelineVerification, ASpotCheckedRejectedChildWaitsForAConfirmation) {
  CampaignConfig config = Config();
  config.scheduler.verify_sample = 1.0;
  RunPipeline run(config, VerifyPolicy::kAdopted, InitialRunState(config, 0));
  const std::uint64_t initial = run.Mandatory()->id;
  run.Offer(initial, {WorkerId("a"), Outcome(0.5)}, {});
  run.Offer(initial, {WorkerId("b"), Outcome(0.5)}, {});
  const std::uint64_t child = run.Mandatory()->id;
  const RunPipeline::Outcome first = run.Offer(child, {WorkerId("a"), Outcome(0.2)}, {});
  EXPECT_EQ(first.applied, 0);
  EXPECT_EQ(first.wants_answer, (std::vector<std::uint64_t>{child}));
  std::vector<Confirmation> how;
  run.Offer(child, {WorkerId("b"), Outcome(0.2)},
            [&](const RunPipeline::Applied& a, const RunState&) { how.push_back(a.confirmation); });
  EXPECT_EQ(how, (std::vector<Confirmation>{Confirmation::kConfirmed}));
}

TEST(RunPipelineVerification, AConfirmedResultCountsTheSmallerCpuTime) {
  const CampaignConfig config = Config();
  RunPipeline run(config, VerifyPolicy::kAdopted, InitialRunState(config, 0));
  const std::uint64_t initial = run.Mandatory()->id;
  Answer a{WorkerId("a"), Outcome(0.5)}, b{WorkerId("b"), Outcome(0.5)};
  a.result.cpu_seconds = 900;
  b.result.cpu_seconds = 0.25;
  run.Offer(initial, a, {});
  run.Offer(initial, b, {});
  EXPECT_EQ(run.state().cpu_seconds_spent, 0.25);
}

// The run's first evaluation (the initial parent) under "adopted": it waits for a second worker.
TEST(RunPipelineVerification, TheInitialParentWaitsForASecondAnswer) {
  const CampaignConfig config = Config();
  RunPipeline run(config, VerifyPolicy::kAdopted, InitialRunState(config, 0));
  RunPipeline::Slot* initial = run.Mandatory();
  ASSERT_NE(initial, nullptr);
  const std::uint64_t id = initial->id;
  initial->MoveTo(SlotStage::kComputing);
  RunPipeline::Outcome first = run.Offer(id, {WorkerId("a"), Outcome(0.5)}, {});
  EXPECT_EQ(first.applied, 0);
  EXPECT_EQ(first.wants_answer, (std::vector<std::uint64_t>{id}));
  RunPipeline::Outcome liar = run.Offer(id, {WorkerId("b"), Outcome(0.9)}, {});
  EXPECT_EQ(liar.applied, 0);
  EXPECT_EQ(liar.wants_answer, (std::vector<std::uint64_t>{id})) << "a mismatch asks a third worker";
  RunPipeline::Outcome third = run.Offer(id, {WorkerId("c"), Outcome(0.5)}, {});
  EXPECT_EQ(third.applied, 1);
  ASSERT_EQ(third.verified.size(), 1u);
  EXPECT_EQ(third.verified[0].verdict.disagreeing, (std::vector<WorkerId>{WorkerId("b")}));
  EXPECT_EQ(run.state().parent_fitness, 0.5);
}

TEST(RunPipelineVerification, ARejectedChildIsAppliedOnItsOwnWord) {
  CampaignConfig config = Config();
  config.scheduler.verify_sample = 0;  // (no spot check)
  RunPipeline run(config, VerifyPolicy::kAdopted, InitialRunState(config, 0));
  const std::uint64_t initial = run.Mandatory()->id;
  run.Offer(initial, {WorkerId("a"), Outcome(0.5)}, {});
  run.Offer(initial, {WorkerId("b"), Outcome(0.5)}, {});
  ASSERT_EQ(run.state().phase, RunPhase::kChild);
  const std::uint64_t child = run.Mandatory()->id;
  EXPECT_EQ(run.Offer(child, {WorkerId("a"), Outcome(0.2)}, {}).applied, 1);
}

TEST(RunPipelineVerification, AForgottenAnswerIsAskedForAgain) {
  const CampaignConfig config = Config();
  RunPipeline run(config, VerifyPolicy::kAdopted, InitialRunState(config, 0));
  const std::uint64_t initial = run.Mandatory()->id;
  run.Offer(initial, {WorkerId("liar"), Outcome(0.9)}, {});
  EXPECT_TRUE(run.ForgetAnswersOf(WorkerId("liar")).empty());
  ASSERT_NE(run.Mandatory(), nullptr) << "with its only answer forgotten, the slot needs a worker again";
  EXPECT_EQ(run.Mandatory()->id, initial);
}

// A deterministic honest evaluator.
EvaluationResult Honest(const PendingEvaluation& p) {
  Fnv1a64 hash;
  hash.Add(p.genome.genes().data(), p.genome.size() * sizeof(double));
  hash.Add(&p.target_distance, sizeof p.target_distance);
  const std::uint64_t h = hash.value();
  const double u = static_cast<double>(h >> 11) * 0x1.0p-53;
  return u > 0.96 ? Outcome(1.9, true, p.steps) : Outcome(std::min(u, 0.95), false, p.steps);
}

struct Step {
  std::int64_t ordinal;
  double fitness;
  bool adopted;
  bool operator==(const Step&) const = default;
};

std::vector<Step> Sequential(const CampaignConfig& config) {
  RunState s = InitialRunState(config, 0);
  std::vector<Step> steps;
  while (auto next = NextEvaluation(config, s)) {
    const EvaluationResult r = Honest(*next);
    steps.push_back({next->ordinal, r.fitness, Apply(config, s, *next, r).adopted.has_value()});
  }
  return steps;
}

// Three workers answer the run's evaluations in turn, one of them lying (a high fitness and a
// success, every time): with "adopted" or "all" the run is the honest run, and only the liar
// disagreed.
TEST(RunPipelineVerification, ALiarAmongHonestWorkersChangesNothing) {
  const CampaignConfig config = Config(/*budget=*/30000);
  const std::vector<Step> expected = Sequential(config);
  ASSERT_GT(expected.size(), 100u);
  const std::vector<std::string> workers = {"honest-1", "liar", "honest-2"};
  auto answer_of = [](const std::string& worker, const PendingEvaluation& p) {
    return worker == "liar" ? Outcome(1.9, true, p.steps) : Honest(p);
  };
  for (VerifyPolicy policy : {VerifyPolicy::kAdopted, VerifyPolicy::kAll}) {
    RunPipeline run(config, policy, InitialRunState(config, 0));
    std::vector<Step> steps;
    std::set<WorkerId> disagreeing;
    auto record = [&](const RunPipeline::Applied& a, const RunState&) {
      steps.push_back({a.pending.ordinal, a.result.fitness, a.transition.adopted.has_value()});
    };
    std::size_t turn = 0;
    for (int guard = 0; guard < 100000 && !run.done(); ++guard) {
      RunPipeline::Slot* slot = run.Mandatory();
      ASSERT_NE(slot, nullptr) << "the head is always answered to a decision before the next";
      const std::uint64_t id = slot->id;
      slot->MoveTo(SlotStage::kComputing);
      const std::string first = workers[turn++ % workers.size()];
      RunPipeline::Outcome outcome = run.Offer(id, {WorkerId(first), answer_of(first, slot->pending)}, record);
      // More answers while the slot wants them, each from a worker that has not answered it.
      for (int round = 0; !outcome.wants_answer.empty(); ++round) {
        ASSERT_LT(round, 3) << "three workers and still undecided";
        RunPipeline::Slot* wanting = run.Find(outcome.wants_answer.front());
        ASSERT_NE(wanting, nullptr);
        std::string next;
        for (const std::string& candidate : workers) {
          bool answered = false;
          for (const Answer& a : wanting->answers) answered = answered || a.worker == WorkerId(candidate);
          if (!answered && next.empty()) next = candidate;
        }
        ASSERT_FALSE(next.empty());
        for (const auto& v : outcome.verified)
          disagreeing.insert(v.verdict.disagreeing.begin(), v.verdict.disagreeing.end());
        outcome = run.Offer(wanting->id, {WorkerId(next), answer_of(next, wanting->pending)}, record);
      }
      for (const auto& v : outcome.verified)
        disagreeing.insert(v.verdict.disagreeing.begin(), v.verdict.disagreeing.end());
    }
    ASSERT_TRUE(run.done()) << VerifyPolicyName(policy);
    EXPECT_EQ(steps, expected) << VerifyPolicyName(policy);
    EXPECT_EQ(disagreeing, (std::set<WorkerId>{WorkerId("liar")})) << VerifyPolicyName(policy);
  }
}

// Without verification the same liar moves the run: the test above is not vacuous.
TEST(RunPipelineVerification, WithoutVerificationTheLiarGetsIn) {
  const CampaignConfig config = Config(/*budget=*/30000);
  RunPipeline run(config, VerifyPolicy::kNone, InitialRunState(config, 0));
  for (int guard = 0; guard < 1000 && !run.done() && run.state().successes == 0; ++guard) {
    RunPipeline::Slot* slot = run.Mandatory();
    ASSERT_NE(slot, nullptr);
    run.Offer(slot->id, {WorkerId("liar"), Outcome(1.9, true, slot->pending.steps)}, {});
  }
  EXPECT_GT(run.state().successes, 0);
  EXPECT_NE(Sequential(config).front().fitness, 1.9);
}

// A liar that lies only where no confirmation is asked: it answers every child that the honest
// answer would have the run reject with an early stop after 52 steps (the run's steps_spent and its
// budget move), and honestly otherwise. Only the spot check confirms such children; the number of
// lies applied before it is caught is geometric in the sample (docs/verification.md): seeded, so
// exactly reproducible.
struct SelectiveLiar {
  std::int64_t lies_applied = 0;  // before it was caught
  bool caught = false;
};

SelectiveLiar RunWithSelectiveLiar(double sample) {
  CampaignConfig config = Config(/*budget=*/60000);
  config.scheduler.verify_sample = sample;
  RunPipeline run(config, VerifyPolicy::kAdopted, InitialRunState(config, 0));
  SelectiveLiar out;
  auto lie_about = [&](const PendingEvaluation& p, const RunState& s) {
    EvaluationResult r = Honest(p);
    const bool rejected = s.phase == RunPhase::kChild && !MayChangeTheRun(s, r);
    if (rejected && p.steps > 52) r.steps_simulated = 52;
    return r;
  };
  for (int guard = 0; guard < 100000 && !run.done() && !out.caught; ++guard) {
    RunPipeline::Slot* slot = run.Mandatory();
    if (slot == nullptr) break;
    const std::uint64_t id = slot->id;
    const PendingEvaluation pending = slot->pending;
    const RunState before = run.state();
    auto record = [&](const RunPipeline::Applied& a, const RunState&) {
      if (a.worker == WorkerId("liar") && a.result.steps_simulated != Honest(a.pending).steps_simulated)
        ++out.lies_applied;
    };
    RunPipeline::Outcome o = run.Offer(id, {WorkerId("liar"), lie_about(pending, before)}, record);
    for (const char* next : {"honest-1", "honest-2"}) {
      if (o.wants_answer.empty()) break;
      for (const auto& v : o.verified) out.caught = out.caught || !v.verdict.disagreeing.empty();
      o = run.Offer(id, {WorkerId(next), Honest(pending)}, record);
    }
    for (const auto& v : o.verified) {
      for (const WorkerId& w : v.verdict.disagreeing) out.caught = out.caught || w == WorkerId("liar");
    }
  }
  return out;
}

TEST(SpotChecks, ALiarAboutRejectedChildrenIsCaughtWithinTheSamplesBound) {
  const SelectiveLiar without = RunWithSelectiveLiar(0.0);
  EXPECT_FALSE(without.caught) << "without spot checks nothing confirms a rejected child";
  EXPECT_GT(without.lies_applied, 100) << "the liar lied too little to test anything";
  const SelectiveLiar with = RunWithSelectiveLiar(0.05);
  EXPECT_TRUE(with.caught);
  // (1 - 0.05)^k: surviving 90 lies has probability 1%; the seeded draw is below that.
  EXPECT_LT(with.lies_applied, 90);
  EXPECT_EQ(RunWithSelectiveLiar(0.05).lies_applied, with.lies_applied) << "the spot check is seeded";
}

TEST(Decide, WhereTwoMachinesMustConfirmALoneMachineConfirmsNothing) {
  const ConfirmRules two{.keys_name_machines = false, .lone_machine_confirms = false};
  // The same lone answers that self-confirm under 1 (above) decide nothing under 2, and cut nobody off.
  const Verdict lone = Decide({From("a", "local", "", 0.3), From("b", "local", "", 0.3, true)}, two);
  EXPECT_FALSE(lone.decided());
  EXPECT_TRUE(lone.disagreeing.empty());
  // One key on two connections from one address telling the same lie: nothing, however often.
  EXPECT_FALSE(Decide({From("rack1", "10.0.0.9", "K", 1.9), From("rack4", "10.0.0.9", "K", 1.9, true),
                       From("rack1", "10.0.0.9", "K", 1.9, true)},
                      two)
                   .decided());
  // A lone machine's processes outvoting a bad one: not under 2 either.
  EXPECT_FALSE(Decide({From("bad", "local", "", 0.9), From("good-1", "local", "", 0.3, true),
                       From("good-2", "local", "", 0.3, true)},
                      two)
                   .decided());
  // Two machines still confirm.
  EXPECT_EQ(Decide({From("a", "10.0.0.1", "", 0.3), From("b", "10.0.0.2", "", 0.3)}, two).kind,
            Verdict::Kind::kConfirmed);
}

}  // namespace
}  // namespace chainlab
