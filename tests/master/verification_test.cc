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
  const Verdict one = Decide({{"a", Outcome(0.3)}});
  EXPECT_FALSE(one.agreed);
  const Verdict mismatch = Decide({{"a", Outcome(0.3)}, {"b", Outcome(0.9)}});
  EXPECT_FALSE(mismatch.agreed) << "one against one decides nothing";
  const Verdict third = Decide({{"a", Outcome(0.3)}, {"b", Outcome(0.9)}, {"c", Outcome(0.3)}});
  ASSERT_TRUE(third.agreed);
  EXPECT_EQ(*third.agreed, 0u);
  EXPECT_EQ(third.agreeing, (std::vector<std::string>{"a", "c"}));
  EXPECT_EQ(third.disagreeing, (std::vector<std::string>{"b"}));
}

TEST(Decide, OneWorkerTwiceDecidesOnlyWhenItIsAlone) {
  EXPECT_FALSE(Decide({{"a", Outcome(0.3)}, {"a", Outcome(0.3)}}).agreed);
  const Verdict alone = Decide({{"a", Outcome(0.3)}, {"a", Outcome(0.3), true}});
  ASSERT_TRUE(alone.agreed);
  EXPECT_TRUE(alone.disagreeing.empty());
  const Verdict flaky = Decide({{"a", Outcome(0.3)}, {"a", Outcome(0.4), true}});
  EXPECT_FALSE(flaky.agreed);
  EXPECT_EQ(flaky.disagreeing, (std::vector<std::string>{"a"})) << "a worker contradicting itself";
}

// The run's first evaluation (the initial parent) under "adopted": it waits for a second worker.
TEST(RunPipelineVerification, TheInitialParentWaitsForASecondAnswer) {
  const CampaignConfig config = Config();
  RunPipeline run(config, VerifyPolicy::kAdopted, InitialRunState(config, 0));
  RunPipeline::Slot* initial = run.Mandatory();
  ASSERT_NE(initial, nullptr);
  const std::uint64_t id = initial->id;
  initial->dispatched = true;
  RunPipeline::Outcome first = run.Offer(id, {"a", Outcome(0.5)}, {});
  EXPECT_EQ(first.applied, 0);
  EXPECT_EQ(first.wants_answer, (std::vector<std::uint64_t>{id}));
  RunPipeline::Outcome liar = run.Offer(id, {"b", Outcome(0.9)}, {});
  EXPECT_EQ(liar.applied, 0);
  EXPECT_EQ(liar.wants_answer, (std::vector<std::uint64_t>{id})) << "a mismatch asks a third worker";
  RunPipeline::Outcome third = run.Offer(id, {"c", Outcome(0.5)}, {});
  EXPECT_EQ(third.applied, 1);
  ASSERT_EQ(third.verified.size(), 1u);
  EXPECT_EQ(third.verified[0].verdict.disagreeing, (std::vector<std::string>{"b"}));
  EXPECT_EQ(run.state().parent_fitness, 0.5);
}

TEST(RunPipelineVerification, ARejectedChildIsAppliedOnItsOwnWord) {
  const CampaignConfig config = Config();
  RunPipeline run(config, VerifyPolicy::kAdopted, InitialRunState(config, 0));
  const std::uint64_t initial = run.Mandatory()->id;
  run.Offer(initial, {"a", Outcome(0.5)}, {});
  run.Offer(initial, {"b", Outcome(0.5)}, {});
  ASSERT_EQ(run.state().phase, RunPhase::kChild);
  const std::uint64_t child = run.Mandatory()->id;
  EXPECT_EQ(run.Offer(child, {"a", Outcome(0.2)}, {}).applied, 1);
}

TEST(RunPipelineVerification, AForgottenAnswerIsAskedForAgain) {
  const CampaignConfig config = Config();
  RunPipeline run(config, VerifyPolicy::kAdopted, InitialRunState(config, 0));
  const std::uint64_t initial = run.Mandatory()->id;
  run.Offer(initial, {"liar", Outcome(0.9)}, {});
  EXPECT_TRUE(run.ForgetAnswersOf("liar").empty());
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
    std::set<std::string> disagreeing;
    auto record = [&](const RunPipeline::Applied& a, const RunState&) {
      steps.push_back({a.pending.ordinal, a.result.fitness, a.transition.adopted.has_value()});
    };
    std::size_t turn = 0;
    for (int guard = 0; guard < 100000 && !run.done(); ++guard) {
      RunPipeline::Slot* slot = run.Mandatory();
      ASSERT_NE(slot, nullptr) << "the head is always answered to a decision before the next";
      const std::uint64_t id = slot->id;
      slot->dispatched = true;
      const std::string first = workers[turn++ % workers.size()];
      RunPipeline::Outcome outcome = run.Offer(id, {first, answer_of(first, slot->pending)}, record);
      // More answers while the slot wants them, each from a worker that has not answered it.
      for (int round = 0; !outcome.wants_answer.empty(); ++round) {
        ASSERT_LT(round, 3) << "three workers and still undecided";
        RunPipeline::Slot* wanting = run.Find(outcome.wants_answer.front());
        ASSERT_NE(wanting, nullptr);
        std::string next;
        for (const std::string& candidate : workers) {
          bool answered = false;
          for (const Answer& a : wanting->answers) answered = answered || a.worker == candidate;
          if (!answered && next.empty()) next = candidate;
        }
        ASSERT_FALSE(next.empty());
        for (const auto& v : outcome.verified)
          disagreeing.insert(v.verdict.disagreeing.begin(), v.verdict.disagreeing.end());
        outcome = run.Offer(wanting->id, {next, answer_of(next, wanting->pending)}, record);
      }
      for (const auto& v : outcome.verified)
        disagreeing.insert(v.verdict.disagreeing.begin(), v.verdict.disagreeing.end());
    }
    ASSERT_TRUE(run.done()) << VerifyPolicyName(policy);
    EXPECT_EQ(steps, expected) << VerifyPolicyName(policy);
    EXPECT_EQ(disagreeing, (std::set<std::string>{"liar"})) << VerifyPolicyName(policy);
  }
}

// Without verification the same liar moves the run: the test above is not vacuous.
TEST(RunPipelineVerification, WithoutVerificationTheLiarGetsIn) {
  const CampaignConfig config = Config(/*budget=*/30000);
  RunPipeline run(config, VerifyPolicy::kNone, InitialRunState(config, 0));
  for (int guard = 0; guard < 1000 && !run.done() && run.state().successes == 0; ++guard) {
    RunPipeline::Slot* slot = run.Mandatory();
    ASSERT_NE(slot, nullptr);
    run.Offer(slot->id, {"liar", Outcome(1.9, true, slot->pending.steps)}, {});
  }
  EXPECT_GT(run.state().successes, 0);
  EXPECT_NE(Sequential(config).front().fitness, 1.9);
}

}  // namespace
}  // namespace chainlab
