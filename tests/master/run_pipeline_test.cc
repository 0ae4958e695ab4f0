// Tests of master/run_pipeline.h and the predictions it is built on (PredictedEvaluation,
// ChangesTheRun in campaign/hill_climber.h): the invalidation rule on synthetic result sequences
// (adoption, success and harden, Failure() and ease, re-evaluation, results out of order, a late
// result of a voided evaluation, a duplicate), and the invariant itself: a run driven through the
// pipeline, with any window and results in any order, makes exactly the transitions of the
// sequential climber.
#include "master/run_pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "campaign/campaign_config.h"
#include "campaign/hill_climber.h"
#include "common/fnv_hash.h"
#include "tests/campaign/test_campaign.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::OneTrialCampaign;
using testing::Outcome;
using testing::SameGenome;

CampaignConfig PipelineConfig(int failure_generations = 5, double budget = 1e12) {
  return OneTrialCampaign({.name = "pipeline",
                           .seed = 11,
                           .budget = budget,
                           .scaffold = "failure_generations = " + std::to_string(failure_generations)});
}

// A run in kChild with parent fitness 0.5 (its initial parent, rejected nothing yet); confirmed by
// a second worker if the policy asks.
RunPipeline ChildPhase(const CampaignConfig& config, VerifyPolicy policy = VerifyPolicy::kNone) {
  RunPipeline run(config, policy, InitialRunState(config, 0));
  RunPipeline::Slot* initial = run.Mandatory();
  EXPECT_NE(initial, nullptr);
  initial->MoveTo(SlotStage::kComputing);
  const std::uint64_t id = initial->id;
  if (!run.Offer(id, Answer{WorkerId("w"), Outcome(0.5)}, {}).wants_answer.empty())
    run.Offer(id, Answer{WorkerId("v"), Outcome(0.5)}, {});
  EXPECT_EQ(run.state().phase, RunPhase::kChild);
  return run;
}

// The evaluation the sequential climber makes after `results` are applied from `s`.
PendingEvaluation SequentialAfter(const CampaignConfig& config, RunState s,
                                  const std::vector<EvaluationResult>& results) {
  for (const EvaluationResult& r : results) {
    std::optional<PendingEvaluation> next = NextEvaluation(config, s);
    EXPECT_TRUE(next.has_value());
    Apply(config, s, *next, r);
  }
  std::optional<PendingEvaluation> next = NextEvaluation(config, s);
  EXPECT_TRUE(next.has_value());
  return *next;
}

// Whether a slot's data agree with its stage: answers exactly when it is past kComputing, a result
// to apply exactly when it is decided, self-confirmed only when verified.
bool Consistent(const RunPipeline::Slot& slot) {
  const bool unanswered = slot.stage() == SlotStage::kWaiting || slot.stage() == SlotStage::kComputing;
  return slot.answers.empty() == unanswered && slot.result.has_value() == slot.Decided() &&
         (!slot.self_confirmed || slot.stage() == SlotStage::kVerified);
}

// Fills the window to `k` slots (mandatory first) and marks them dispatched; their ids.
std::vector<std::uint64_t> Fill(RunPipeline& run, int k) {
  std::vector<std::uint64_t> ids;
  if (RunPipeline::Slot* head = run.Mandatory()) {
    head->MoveTo(SlotStage::kComputing);
    ids.push_back(head->id);
  }
  while (RunPipeline::Slot* slot = run.Speculate(k)) {
    slot->MoveTo(SlotStage::kComputing);
    ids.push_back(slot->id);
  }
  return ids;
}

TEST(PredictedEvaluation, IsWhatNextEvaluationGivesAfterRejectedChildren) {
  const CampaignConfig config = PipelineConfig(/*failure_generations=*/50);
  RunPipeline run = ChildPhase(config);
  RunState sequential = run.state();
  std::vector<PendingEvaluation> predicted;
  for (int ahead = 1; ahead <= 6; ++ahead) predicted.push_back(*PredictedEvaluation(config, run.state(), ahead));
  ASSERT_TRUE(NextEvaluation(config, sequential));
  Apply(config, sequential, *NextEvaluation(config, sequential), Outcome(0.1));  // rejected
  for (const PendingEvaluation& p : predicted) {
    auto next = NextEvaluation(config, sequential);
    ASSERT_TRUE(next);
    EXPECT_EQ(p.ordinal, next->ordinal);
    EXPECT_EQ(p.seed, next->seed);
    EXPECT_EQ(p.steps, next->steps);
    EXPECT_EQ(p.target_distance, next->target_distance);
    EXPECT_EQ(p.replacements, next->replacements);
    EXPECT_TRUE(SameGenome(p.genome, next->genome));
    Apply(config, sequential, *next, Outcome(0.1));
  }
}

TEST(PredictedEvaluation, NeverCrossesTheFailure) {
  const CampaignConfig config = PipelineConfig(/*failure_generations=*/5);
  RunPipeline run = ChildPhase(config);
  // Five children to the Failure(): the next one and four predicted, no more.
  EXPECT_TRUE(PredictedEvaluation(config, run.state(), 4));
  EXPECT_FALSE(PredictedEvaluation(config, run.state(), 5));
  EXPECT_EQ(Fill(run, 64).size(), 5u);
}

TEST(PredictedEvaluation, NothingBeforeTheInitialParentIsKnown) {
  const CampaignConfig config = PipelineConfig();
  RunPipeline run(config, VerifyPolicy::kNone, InitialRunState(config, 0));
  ASSERT_NE(run.Mandatory(), nullptr);
  EXPECT_EQ(run.Speculate(8), nullptr);
}

TEST(RunPipeline, ResultsOutOfOrderAreAppliedInOrder) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config);
  const std::vector<std::uint64_t> ids = Fill(run, 4);
  ASSERT_EQ(ids.size(), 4u);
  std::vector<std::int64_t> order;
  auto record = [&](const RunPipeline::Applied& a, const RunState&) { order.push_back(a.pending.ordinal); };
  EXPECT_EQ(run.Offer(ids[2], Answer{WorkerId("w"), Outcome(0.1)}, record).applied, 0);
  EXPECT_EQ(run.Offer(ids[1], Answer{WorkerId("w"), Outcome(0.1)}, record).applied, 0);
  EXPECT_EQ(run.Offer(ids[0], Answer{WorkerId("w"), Outcome(0.1)}, record).applied, 3);
  EXPECT_EQ(run.Offer(ids[3], Answer{WorkerId("w"), Outcome(0.1)}, record).applied, 1);
  EXPECT_EQ(order, (std::vector<std::int64_t>{1, 2, 3, 4}));
  EXPECT_EQ(run.state().generation, 4);
  EXPECT_EQ(run.state().speculation.applied, 3);
  EXPECT_EQ(run.state().speculation.wasted, 0);
}

TEST(RunPipeline, AnAdoptionVoidsEveryLaterEvaluation) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config);
  const std::vector<std::uint64_t> ids = Fill(run, 4);
  // Slot 2 answers an adoption ahead of its turn: slot 3, predicted assuming it would not, goes at once.
  const RunPipeline::Outcome early = run.Offer(ids[2], Answer{WorkerId("w"), Outcome(0.9)}, {});
  EXPECT_EQ(early.applied, 0);
  ASSERT_EQ(early.discarded.size(), 1u);
  EXPECT_EQ(early.discarded[0].id, ids[3]);
  EXPECT_EQ(run.Speculate(4), nullptr) << "nothing is predicted behind it while slot 0 and 1 are out";
  const RunPipeline::Outcome outcome = run.Offer(ids[0], Answer{WorkerId("w"), Outcome(0.7)}, {});  // adopted
  EXPECT_EQ(outcome.applied, 1);
  ASSERT_EQ(outcome.discarded.size(), 2u);
  EXPECT_EQ(outcome.discarded[0].stage(), SlotStage::kComputing);  // slot 1: to cancel
  EXPECT_EQ(outcome.discarded[1].stage(), SlotStage::kAccepted);   // slot 2: its result came, wasted work
  EXPECT_EQ(run.state().parent_fitness, 0.7);
  EXPECT_EQ(run.state().lineage_length, 2);
  EXPECT_EQ(run.state().speculation.wasted, 3);
  EXPECT_EQ(run.state().speculation.wasted_steps, 100);
  // Late results of voided evaluations change nothing.
  EXPECT_TRUE(run.Offer(ids[1], Answer{WorkerId("w"), Outcome(1.0)}, {}).stale);
  EXPECT_TRUE(run.Offer(ids[3], Answer{WorkerId("w"), Outcome(1.0)}, {}).stale);
  EXPECT_EQ(run.state().generation, 1);
  // The next evaluation is the child of the new parent, with an id no voided evaluation had.
  RunPipeline::Slot* next = run.Mandatory();
  ASSERT_NE(next, nullptr);
  EXPECT_EQ(next->pending.ordinal, 2);
  EXPECT_EQ(std::count(ids.begin(), ids.end(), next->id), 0);
}

TEST(RunPipeline, ASuccessAndItsHardenVoidLaterEvaluations) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config);
  const std::vector<std::uint64_t> ids = Fill(run, 3);
  const RunPipeline::Outcome outcome = run.Offer(ids[0], Answer{WorkerId("w"), Outcome(1.9, true)}, {});
  EXPECT_EQ(outcome.discarded.size(), 2u);
  EXPECT_EQ(run.state().phase, RunPhase::kReevaluate);
  EXPECT_EQ(run.state().successes, 1);
  EXPECT_DOUBLE_EQ(run.state().target_distance, 0.01);
}

TEST(RunPipeline, FailureAndItsEaseEndTheWindowExactlyThere) {
  const CampaignConfig config = PipelineConfig(/*failure_generations=*/3);
  RunPipeline run = ChildPhase(config);
  const std::vector<std::uint64_t> ids = Fill(run, 8);
  ASSERT_EQ(ids.size(), 3u) << "the window stops at the child that fails";
  for (std::uint64_t id : ids) run.Offer(id, Answer{WorkerId("w"), Outcome(0.1)}, {});
  EXPECT_EQ(run.state().easings, 1);
  EXPECT_EQ(run.state().phase, RunPhase::kReevaluate);
  EXPECT_EQ(run.state().evaluation_steps, 110);
  EXPECT_EQ(run.state().speculation.wasted, 0);
}

TEST(RunPipeline, AReevaluationThatDoesNotSucceedKeepsThePredictionsAfterIt) {
  const CampaignConfig config = PipelineConfig(/*failure_generations=*/2);
  RunPipeline run = ChildPhase(config);
  for (std::uint64_t id : Fill(run, 2)) run.Offer(id, Answer{WorkerId("w"), Outcome(0.1)}, {});  // Failure(): ease
  ASSERT_EQ(run.state().phase, RunPhase::kReevaluate);
  const std::vector<std::uint64_t> ids = Fill(run, 3);  // re-evaluation, then two children
  ASSERT_EQ(ids.size(), 3u);
  run.Offer(ids[1], Answer{WorkerId("w"), Outcome(0.2)}, {});
  const RunPipeline::Outcome outcome = run.Offer(ids[0], Answer{WorkerId("w"), Outcome(0.3)}, {});  // not a success
  EXPECT_EQ(outcome.applied, 2);
  EXPECT_TRUE(outcome.discarded.empty());
  EXPECT_EQ(run.state().parent_fitness, 0.3);
  EXPECT_EQ(run.state().generation, 3);
}

TEST(RunPipeline, AReevaluationThatSucceedsVoidsThePredictionsAfterIt) {
  const CampaignConfig config = PipelineConfig(/*failure_generations=*/2);
  RunPipeline run = ChildPhase(config);
  for (std::uint64_t id : Fill(run, 2)) run.Offer(id, Answer{WorkerId("w"), Outcome(0.1)}, {});
  const std::vector<std::uint64_t> ids = Fill(run, 3);
  const RunPipeline::Outcome outcome = run.Offer(ids[0], Answer{WorkerId("w"), Outcome(1.9, true)}, {});
  EXPECT_EQ(outcome.discarded.size(), 2u);
  EXPECT_EQ(run.state().phase, RunPhase::kReevaluate);  // re-evaluated again at the new distance
}

TEST(RunPipeline, ADuplicateResultIsStale) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config);
  const std::vector<std::uint64_t> ids = Fill(run, 2);
  EXPECT_FALSE(run.Offer(ids[1], Answer{WorkerId("w"), Outcome(0.1)}, {}).stale);
  EXPECT_TRUE(run.Offer(ids[1], Answer{WorkerId("w"), Outcome(0.4)}, {}).stale)
      << "a second answer for an answered slot";
  EXPECT_EQ(run.Offer(ids[0], Answer{WorkerId("w"), Outcome(0.1)}, {}).applied, 2);
  EXPECT_TRUE(run.Offer(ids[0], Answer{WorkerId("w"), Outcome(0.1)}, {}).stale) << "an answer for an applied slot";
  EXPECT_EQ(run.state().evaluations, 3);
}

TEST(RunPipeline, TheBudgetEndsTheRunAndVoidsWhatIsAhead) {
  const CampaignConfig config = PipelineConfig(50, /*budget=*/250);
  RunPipeline run = ChildPhase(config);  // 100 steps spent
  const std::vector<std::uint64_t> ids = Fill(run, 4);
  run.Offer(ids[0], Answer{WorkerId("w"), Outcome(0.1)}, {});                                       // 200
  const RunPipeline::Outcome outcome = run.Offer(ids[1], Answer{WorkerId("w"), Outcome(0.1)}, {});  // 300: spent
  EXPECT_TRUE(outcome.finished);
  EXPECT_EQ(outcome.discarded.size(), 2u);
  EXPECT_TRUE(run.done());
  EXPECT_EQ(run.state().steps_spent, 300);
  EXPECT_EQ(run.Mandatory(), nullptr);
}

TEST(RunPipeline, PredictionsGoOnFromAnAdoptionWaitingForItsConfirmation) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config, VerifyPolicy::kAdopted);
  RunPipeline::Slot* head = run.Mandatory();
  ASSERT_NE(head, nullptr);
  head->MoveTo(SlotStage::kComputing);
  const std::uint64_t adopted = head->id;
  EXPECT_EQ(run.Offer(adopted, Answer{WorkerId("a"), Outcome(0.7)}, {}).wants_answer,
            std::vector<std::uint64_t>{adopted});
  // While a second worker confirms it, the window goes on from the adoption it claims.
  RunPipeline::Slot* ahead = run.Speculate(2);
  ASSERT_NE(ahead, nullptr);
  ahead->MoveTo(SlotStage::kComputing);
  const std::uint64_t ahead_id = ahead->id;
  const PendingEvaluation expected = SequentialAfter(config, InitialRunState(config, 0), {Outcome(0.5), Outcome(0.7)});
  EXPECT_EQ(ahead->pending.ordinal, expected.ordinal);
  EXPECT_TRUE(SameGenome(ahead->pending.genome, expected.genome)) << "the child of the adopted child";
  RunPipeline::Slot* second = run.Speculate(2);
  ASSERT_NE(second, nullptr) << "a slot waiting for its confirmation is not being computed";
  second->MoveTo(SlotStage::kComputing);
  EXPECT_EQ(run.Speculate(2), nullptr) << "two are being computed: the limit";
  // Confirmed: applied, and the prediction stands and is applied next.
  const RunPipeline::Outcome confirmed = run.Offer(adopted, Answer{WorkerId("b"), Outcome(0.7)}, {});
  EXPECT_EQ(confirmed.applied, 1);
  EXPECT_TRUE(confirmed.discarded.empty());
  EXPECT_EQ(run.Offer(ahead_id, Answer{WorkerId("a"), Outcome(0.2)}, {}).applied, 1);
  EXPECT_EQ(run.state().lineage_length, 2);
  EXPECT_EQ(run.state().generation, 2);
  EXPECT_EQ(run.state().speculation.applied, 1);
  EXPECT_EQ(run.state().speculation.wasted, 0);
}

TEST(RunPipeline, AnAnswerAheadIsDecidedAgainstTheStateItWillBeAppliedTo) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config, VerifyPolicy::kAdopted);  // parent fitness 0.5
  RunPipeline::Slot* head = run.Mandatory();
  ASSERT_NE(head, nullptr);
  head->MoveTo(SlotStage::kComputing);
  const std::uint64_t adopted = head->id;
  run.Offer(adopted, Answer{WorkerId("a"), Outcome(0.9)}, {});  // an adoption, to be confirmed
  RunPipeline::Slot* ahead = run.Speculate(2);
  ASSERT_NE(ahead, nullptr);
  ahead->MoveTo(SlotStage::kComputing);
  // 0.7 would be adopted against the current parent (0.5), but it is applied after the adoption of
  // 0.9: a rejection, which needs no confirmation.
  EXPECT_TRUE(run.Offer(ahead->id, Answer{WorkerId("a"), Outcome(0.7)}, {}).wants_answer.empty());
  const RunPipeline::Outcome confirmed = run.Offer(adopted, Answer{WorkerId("b"), Outcome(0.9)}, {});
  EXPECT_EQ(confirmed.applied, 2);
  EXPECT_EQ(run.state().parent_fitness, 0.9);
  EXPECT_EQ(run.state().lineage_length, 2);
}

TEST(RunPipeline, AConfirmationThatDisagreesDiscardsWhatWasPredictedFromTheFirstAnswer) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config, VerifyPolicy::kAdopted);
  RunPipeline::Slot* head = run.Mandatory();
  ASSERT_NE(head, nullptr);
  head->MoveTo(SlotStage::kComputing);
  const std::uint64_t claimed = head->id;
  run.Offer(claimed, Answer{WorkerId("liar"), Outcome(0.9)}, {});  // claims an adoption
  RunPipeline::Slot* ahead = run.Speculate(2);
  ASSERT_NE(ahead, nullptr);
  ahead->MoveTo(SlotStage::kComputing);
  const std::uint64_t ahead_id = ahead->id;
  EXPECT_FALSE(run.Offer(claimed, Answer{WorkerId("b"), Outcome(0.3)}, {}).wants_answer.empty()) << "no two agree yet";
  const RunPipeline::Outcome decided = run.Offer(claimed, Answer{WorkerId("c"), Outcome(0.3)}, {});  // rejected
  EXPECT_EQ(decided.applied, 1);
  ASSERT_EQ(decided.discarded.size(), 1u);
  EXPECT_EQ(decided.discarded[0].id, ahead_id);
  EXPECT_EQ(run.state().lineage_length, 1);
  EXPECT_EQ(run.state().parent_fitness, 0.5);
  // The run goes on with the initial parent's next child, under an id the voided one did not have.
  RunPipeline::Slot* next = run.Mandatory();
  ASSERT_NE(next, nullptr);
  const PendingEvaluation expected = SequentialAfter(config, InitialRunState(config, 0), {Outcome(0.5), Outcome(0.3)});
  EXPECT_TRUE(SameGenome(next->pending.genome, expected.genome));
  EXPECT_EQ(next->pending.ordinal, expected.ordinal);
  EXPECT_NE(next->id, ahead_id);
  EXPECT_TRUE(run.Offer(ahead_id, Answer{WorkerId("a"), Outcome(0.2)}, {}).stale);
}

TEST(RunPipeline, AReleasedSlotIsDispatchedAgainWithTheSameId) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config);
  const std::vector<std::uint64_t> ids = Fill(run, 2);
  run.Release(ids[0]);
  RunPipeline::Slot* again = run.Mandatory();
  ASSERT_NE(again, nullptr);
  EXPECT_EQ(again->id, ids[0]);
}

// A deterministic stand-in for the simulator: fitness from a hash of the input, a success (fitness
// above 1.825) now and then, fewer steps than asked now and then.
EvaluationResult Synthetic(const PendingEvaluation& p) {
  Fnv1a64 hash;
  hash.Add(p.genome.genes().data(), p.genome.size() * sizeof(double));
  hash.Add(&p.target_distance, sizeof p.target_distance);
  hash.Add(&p.steps, sizeof p.steps);
  const std::uint64_t h = hash.value();
  const double u = static_cast<double>(h >> 11) * 0x1.0p-53;
  EvaluationResult r = Outcome(u < 0.9 ? u : 1.0 + u, u >= 0.95, p.steps - static_cast<int>(h % 7));
  if (!r.success) r.fitness = std::min(r.fitness, 1.8);
  return r;
}

struct Record {
  std::int64_t ordinal;
  double fitness;
  bool adopted, success;
  std::size_t events;
  bool operator==(const Record&) const = default;
};

void PrintTo(const Record& r, std::ostream* os) {
  *os << "{evaluation " << r.ordinal << ", fitness " << r.fitness << (r.adopted ? ", adopted" : "")
      << (r.success ? ", success" : "") << ", " << r.events << " events}";
}

// The first record where `got` and `want` differ, for a readable failure.
std::string FirstDifference(const std::vector<Record>& got, const std::vector<Record>& want) {
  for (std::size_t i = 0; i < std::max(got.size(), want.size()); ++i) {
    if (i < got.size() && i < want.size() && got[i] == want[i]) continue;
    std::ostringstream out;
    out << "record " << i << ": got ";
    if (i < got.size()) PrintTo(got[i], &out);
    else out << "nothing";
    out << ", want ";
    if (i < want.size()) PrintTo(want[i], &out);
    else out << "nothing";
    return out.str();
  }
  return "none";
}

std::vector<Record> Sequential(const CampaignConfig& config) {
  RunState s = InitialRunState(config, 0);
  std::vector<Record> records;
  while (auto next = NextEvaluation(config, s)) {
    const EvaluationResult r = Synthetic(*next);
    const Transition t = Apply(config, s, *next, r);
    records.push_back({next->ordinal, r.fitness, t.adopted.has_value(), t.success.has_value(), t.scaffold.size()});
  }
  return records;
}

// A wrong answer that claims an adoption (without a success): verification must catch it.
EvaluationResult Lie(const PendingEvaluation& p) {
  EvaluationResult r = Synthetic(p);
  r.fitness = 3.0 - r.fitness * 1e-3;  // above any parent's
  r.success = false;
  r.first_success_step = -1;
  return r;
}

// The pipeline with window K, answering a random subset of the dispatched slots in random order,
// now and then losing a lease, and (when results are verified) now and then first answered by a
// worker that lies: the same records as the sequential climber.
TEST(RunPipeline, AnyWindowAndAnyOrderGiveTheSequentialTransitions) {
  const CampaignConfig config = PipelineConfig(/*failure_generations=*/7, /*budget=*/100000);
  const std::vector<Record> expected = Sequential(config);
  ASSERT_GT(expected.size(), 300u);
  int adoptions = 0, successes = 0, events = 0;
  for (const Record& r : expected) {
    adoptions += r.adopted;
    successes += r.success;
    events += static_cast<int>(r.events);
  }
  ASSERT_GT(adoptions, 5);
  ASSERT_GT(successes, 1);
  ASSERT_GT(events, 10);
  struct Item {
    std::uint64_t id;
    PendingEvaluation pending;
    bool confirmation;
  };
  for (VerifyPolicy policy : {VerifyPolicy::kNone, VerifyPolicy::kAdopted}) {
    for (int k : {1, 2, 3, 8, 64}) {
      for (std::uint64_t seed : {1u, 2u, 3u}) {
        const std::string what =
            std::string(VerifyPolicyName(policy)) + " K " + std::to_string(k) + " seed " + std::to_string(seed);
        std::mt19937_64 random(seed * 100 + static_cast<std::uint64_t>(k));
        RunPipeline run(config, policy, InitialRunState(config, 0));
        std::vector<Record> records;
        std::vector<Item> in_flight;
        std::map<std::uint64_t, int> confirmations;  // per id: confirming workers w1, w2, ... so far
        int lies = 0, inconsistent = 0;
        auto record = [&](const RunPipeline::Applied& a, const RunState&) {
          records.push_back({a.pending.ordinal, a.result.fitness, a.transition.adopted.has_value(),
                             a.transition.success.has_value(), a.transition.scaffold.size()});
        };
        auto offer = [&](std::uint64_t id, const Answer& answer) {
          const RunPipeline::Outcome outcome = run.Offer(id, answer, record);
          for (std::uint64_t wanting : outcome.wants_answer) {
            if (const RunPipeline::Slot* slot = run.Find(wanting)) in_flight.push_back({wanting, slot->pending, true});
          }
          for (const Item& each : in_flight) {
            if (const RunPipeline::Slot* slot = run.Find(each.id)) inconsistent += !Consistent(*slot);
          }
          for (const RunPipeline::Slot& voided : outcome.discarded) inconsistent += !Consistent(voided);
        };
        for (int turn = 0; turn < 200000 && !run.done(); ++turn) {
          RunPipeline::Slot* slot = run.Mandatory();
          if (slot == nullptr) slot = run.Undispatched();
          if (slot == nullptr) slot = run.Speculate(k);
          if (slot != nullptr) {
            slot->MoveTo(SlotStage::kComputing);
            in_flight.push_back({slot->id, slot->pending, false});
          }
          if (in_flight.empty() || (slot != nullptr && random() % 2 == 0)) continue;
          const std::size_t pick = random() % in_flight.size();
          const Item item = in_flight[pick];
          in_flight.erase(in_flight.begin() + static_cast<std::ptrdiff_t>(pick));
          if (item.confirmation) {
            std::string worker = "w";  // (not "w" + ...: GCC 12 warns falsely on it, -Wrestrict)
            worker += std::to_string(++confirmations[item.id]);
            offer(item.id, Answer{WorkerId(worker), Synthetic(item.pending)});
          } else if (random() % 20 == 0) {
            run.Release(item.id);  // the lease was lost: dispatched again later
          } else if (policy != VerifyPolicy::kNone && random() % 8 == 0) {
            ++lies;
            offer(item.id, Answer{WorkerId("liar"), Lie(item.pending)});
          } else {
            offer(item.id, Answer{WorkerId("w0"), Synthetic(item.pending)});
            if (policy == VerifyPolicy::kNone && random() % 10 == 0) {
              offer(item.id, Answer{WorkerId("w0"), Synthetic(item.pending)});  // a duplicate
            }
          }
        }
        ASSERT_TRUE(run.done()) << what;
        EXPECT_EQ(inconsistent, 0) << what << ": slots whose data disagree with their stage";
        EXPECT_TRUE(records == expected) << what << ": " << FirstDifference(records, expected);
        if (k > 1) {
          EXPECT_GT(run.state().speculation.applied, 0) << what;
        } else {
          EXPECT_EQ(run.state().speculation.dispatched, 0) << what;
        }
        if (policy != VerifyPolicy::kNone) {
          EXPECT_GT(lies, 10) << what;
        }
      }
    }
  }
}

// The slot's lifecycle (SlotStage): each move the pipeline makes, the data consistent after each.

// An answer from worker `worker`, each worker its own machine (Answer.machine "").
Answer By(const std::string& worker, double fitness) { return Answer{WorkerId(worker), Outcome(fitness)}; }

TEST(SlotStage, ASlotIsDispatchedReleasedDispatchedAgainAndAccepted) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config);
  const std::vector<std::uint64_t> ids = Fill(run, 2);
  RunPipeline::Slot* ahead = run.Find(ids[1]);
  ASSERT_NE(ahead, nullptr);
  EXPECT_EQ(ahead->stage(), SlotStage::kComputing);
  run.Release(ids[1]);
  EXPECT_EQ(ahead->stage(), SlotStage::kWaiting);
  EXPECT_TRUE(ahead->NeedsWorker());
  EXPECT_EQ(run.Undispatched(), ahead);
  ahead->MoveTo(SlotStage::kComputing);
  EXPECT_EQ(run.Computing(), 2);
  run.Offer(ids[1], By("w", 0.1), {});  // a rejection, ahead of its turn: accepted, not applied
  EXPECT_EQ(ahead->stage(), SlotStage::kAccepted);
  EXPECT_TRUE(Consistent(*ahead));
  EXPECT_EQ(run.Computing(), 1);
  run.Release(ids[1]);  // (a lease that ended after its answer came: nothing to do)
  EXPECT_EQ(ahead->stage(), SlotStage::kAccepted);
  EXPECT_EQ(run.Offer(ids[0], By("w", 0.1), {}).applied, 2) << "decided again at the head, and applied";
  EXPECT_EQ(run.window(), 0);
}

TEST(SlotStage, AnAnswerThatNeedsAConfirmationWantsOneAndIsVerifiedByIt) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config, VerifyPolicy::kAll);
  const std::vector<std::uint64_t> ids = Fill(run, 2);
  RunPipeline::Slot* ahead = run.Find(ids[1]);
  ASSERT_NE(ahead, nullptr);
  EXPECT_EQ(run.Offer(ids[1], By("a", 0.1), {}).wants_answer, std::vector<std::uint64_t>{ids[1]});
  EXPECT_EQ(ahead->stage(), SlotStage::kWantsAnswer);
  EXPECT_TRUE(run.Offer(ids[1], By("b", 0.1), {}).wants_answer.empty());
  EXPECT_EQ(ahead->stage(), SlotStage::kVerified);
  EXPECT_TRUE(Consistent(*ahead));
  EXPECT_TRUE(run.Offer(ids[1], By("c", 0.1), {}).stale) << "a verified slot takes no more answers";
  EXPECT_TRUE(run.ForgetAnswersOf(WorkerId("a")).empty());
  EXPECT_EQ(ahead->stage(), SlotStage::kVerified) << "a verdict stands when one of its workers is cut off";
  EXPECT_EQ(ahead->answers.size(), 2u);
}

TEST(SlotStage, ForgettingAnAnswerAsksForAnotherOrAWorkerAgain) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config, VerifyPolicy::kAll);
  const std::vector<std::uint64_t> ids = Fill(run, 3);
  ASSERT_EQ(ids.size(), 3u);
  RunPipeline::Slot* one = run.Find(ids[1]);
  RunPipeline::Slot* two = run.Find(ids[2]);
  run.Offer(ids[1], By("liar", 0.2), {});  // wants a confirmation
  run.Offer(ids[2], By("liar", 0.2), {});
  run.Offer(ids[2], By("b", 0.1), {});  // disputed: wants a third answer
  ASSERT_EQ(two->stage(), SlotStage::kWantsAnswer);
  EXPECT_EQ(run.ForgetAnswersOf(WorkerId("liar")), std::vector<std::uint64_t>{ids[2]});
  EXPECT_EQ(one->stage(), SlotStage::kWaiting) << "no answer left: a worker again";
  EXPECT_TRUE(one->NeedsWorker());
  EXPECT_EQ(two->stage(), SlotStage::kWantsAnswer) << "b's answer left: one more, from another worker";
  EXPECT_EQ(two->answers.size(), 1u);
  EXPECT_TRUE(Consistent(*one));
  EXPECT_TRUE(Consistent(*two));
}

TEST(SlotStage, AWorkerContradictingItselfLeavesTheSlotAnsweredUntilItIsForgotten) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config, VerifyPolicy::kAll);
  const std::vector<std::uint64_t> ids = Fill(run, 2);
  RunPipeline::Slot* ahead = run.Find(ids[1]);
  run.Offer(ids[1], By("a", 0.1), {});
  const RunPipeline::Outcome outcome = run.Offer(ids[1], By("a", 0.2), {});
  ASSERT_EQ(outcome.verified.size(), 1u);
  EXPECT_EQ(outcome.verified[0].verdict.disagreeing, std::vector<WorkerId>{WorkerId("a")});
  EXPECT_TRUE(outcome.wants_answer.empty()) << "nothing is asked before the culprit is cut off";
  EXPECT_EQ(ahead->stage(), SlotStage::kAnswered);
  EXPECT_TRUE(run.ForgetAnswersOf(WorkerId("a")).empty());
  EXPECT_EQ(ahead->stage(), SlotStage::kWaiting);
}

TEST(SlotStage, AnswersThatNeverAgreeSetTheSlotAsideAndItStaysAside) {
  const CampaignConfig config = PipelineConfig(50);
  RunPipeline run = ChildPhase(config, VerifyPolicy::kAll);
  const std::vector<std::uint64_t> ids = Fill(run, 1);
  ASSERT_EQ(ids.size(), 1u);
  RunPipeline::Slot* head = run.Find(ids[0]);
  for (const char* worker : {"a", "b", "c"}) run.Offer(ids[0], By(worker, 0.1 * (1 + (*worker - 'a'))), {});
  EXPECT_EQ(head->stage(), SlotStage::kWantsAnswer);
  EXPECT_EQ(run.Offer(ids[0], By("d", 0.4), {}).set_aside, ids[0]);
  EXPECT_EQ(head->stage(), SlotStage::kSetAside);
  const RunPipeline::Outcome late = run.Offer(ids[0], By("e", 0.1), {});
  EXPECT_FALSE(late.stale);
  EXPECT_EQ(late.applied, 0);
  EXPECT_EQ(head->stage(), SlotStage::kSetAside) << "an answer for a set-aside slot is kept; it stays aside";
  EXPECT_EQ(head->answers.size(), 5u);
  EXPECT_EQ(run.ForgetAnswersOf(WorkerId("d")), std::vector<std::uint64_t>{ids[0]});
  EXPECT_EQ(head->stage(), SlotStage::kWantsAnswer) << "the master asks again once an answer is forgotten";
  EXPECT_TRUE(Consistent(*head));
}

TEST(SlotMoveAllowed, PermitsExactlyTheLifecyclesMoves) {
  using S = SlotStage;
  const std::set<std::pair<S, S>> lifecycle = {
      {S::kWaiting, S::kComputing},    {S::kComputing, S::kWaiting},    {S::kWaiting, S::kAnswered},
      {S::kComputing, S::kAnswered},   {S::kAnswered, S::kAnswered},    {S::kWantsAnswer, S::kAnswered},
      {S::kAccepted, S::kAnswered},    {S::kAnswered, S::kAccepted},    {S::kAnswered, S::kVerified},
      {S::kAnswered, S::kWantsAnswer}, {S::kAnswered, S::kSetAside},    {S::kWantsAnswer, S::kWantsAnswer},
      {S::kSetAside, S::kWantsAnswer}, {S::kAccepted, S::kWantsAnswer}, {S::kAnswered, S::kWaiting},
      {S::kWantsAnswer, S::kWaiting},  {S::kSetAside, S::kWaiting},     {S::kAccepted, S::kWaiting},
  };
  const std::vector<S> all = {S::kWaiting,  S::kComputing, S::kAnswered, S::kWantsAnswer,
                              S::kSetAside, S::kAccepted,  S::kVerified};
  for (S from : all) {
    for (S to : all) {
      EXPECT_EQ(SlotMoveAllowed(from, to), lifecycle.count({from, to}) > 0)
          << SlotStageName(from) << " -> " << SlotStageName(to);
    }
    EXPECT_FALSE(SlotMoveAllowed(S::kVerified, from)) << "a verdict is final: " << SlotStageName(from);
  }
}

TEST(SlotStageDeathTest, DispatchingASlotTwiceIsABugThatStopsTheProcess) {
  RunPipeline::Slot slot;
  slot.MoveTo(SlotStage::kComputing);
  EXPECT_DEATH(slot.MoveTo(SlotStage::kComputing), "moved from computing to computing");
}

}  // namespace
}  // namespace chainlab
