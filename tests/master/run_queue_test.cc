// Tests of master/run_queue.h: mandatory work before any speculative work, speculation shared
// round-robin among the runs, each window within its limit, lost leases first.
#include "master/run_queue.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "campaign/campaign_config.h"
#include "tests/campaign/test_campaign.h"

namespace chainlab {
namespace {

using testing::OneTrialCampaign;
using testing::Outcome;

CampaignConfig QueueConfig(int runs) {
  return OneTrialCampaign({.name = "queue", .seed = 5, .runs = runs, .budget = 1e9, .scaffold = ""});
}

std::vector<RunState> Runs(const CampaignConfig& config) {
  std::vector<RunState> runs;
  for (int id = 0; id < config.total_runs(); ++id) runs.push_back(InitialRunState(config, id));
  return runs;
}

// A child below its parent's 0.5: rejected.
EvaluationResult Low() { return Outcome(0.1); }

// Every run past its initial evaluation (in kChild, parent fitness 0.5), nothing in flight.
void PastTheInitialParents(RunQueue& queue) {
  std::vector<RunQueue::Item> initial;
  while (auto item = queue.Next(1)) initial.push_back(*item);
  ASSERT_EQ(static_cast<int>(initial.size()), queue.size());
  for (const RunQueue::Item& item : initial)
    queue.Offer(item.run_id, item.slot->id, Answer{WorkerId("w"), Outcome(0.5)}, {});
}

TEST(RunQueue, MandatoryWorkOfEveryRunComesBeforeAnySpeculation) {
  const CampaignConfig config = QueueConfig(3);
  RunQueue queue(config, VerifyPolicy::kNone, Runs(config));
  PastTheInitialParents(queue);
  std::vector<RunQueue::Item> items;
  for (int i = 0; i < 6; ++i) items.push_back(*queue.Next(8));
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(items[static_cast<std::size_t>(i)].slot->speculative) << i;
  for (int i = 3; i < 6; ++i) EXPECT_TRUE(items[static_cast<std::size_t>(i)].slot->speculative) << i;
  // The three speculative items went to three different runs (round-robin).
  std::set<int> runs{items[3].run_id, items[4].run_id, items[5].run_id};
  EXPECT_EQ(runs.size(), 3u);
  // A result makes that run's next evaluation mandatory work again: it comes before more speculation.
  const RunQueue::Item first = items[0];
  queue.Offer(first.run_id, first.slot->id, Answer{WorkerId("w"), Low()}, {});
  // Its next evaluation (the predicted one) is already dispatched; the next item is speculative.
  auto next = queue.Next(8);
  ASSERT_TRUE(next);
  EXPECT_TRUE(next->slot->speculative);
}

TEST(RunQueue, WithLimitOneThereIsNoSpeculation) {
  const CampaignConfig config = QueueConfig(2);
  RunQueue queue(config, VerifyPolicy::kNone, Runs(config));
  PastTheInitialParents(queue);
  EXPECT_TRUE(queue.Next(1));
  EXPECT_TRUE(queue.Next(1));
  EXPECT_FALSE(queue.Next(1)) << "both runs have their one evaluation in flight";
}

TEST(RunQueue, EachWindowStaysWithinTheLimit) {
  const CampaignConfig config = QueueConfig(2);
  RunQueue queue(config, VerifyPolicy::kNone, Runs(config));
  PastTheInitialParents(queue);
  std::map<int, int> in_flight;
  while (auto item = queue.Next(4)) ++in_flight[item->run_id];
  EXPECT_EQ(in_flight[0], 4);
  EXPECT_EQ(in_flight[1], 4);
}

TEST(RunQueue, ALostLeaseIsDispatchedFirst) {
  const CampaignConfig config = QueueConfig(3);
  RunQueue queue(config, VerifyPolicy::kNone, Runs(config));
  PastTheInitialParents(queue);
  auto a = *queue.Next(1);
  auto b = *queue.Next(1);
  (void)b;
  queue.Release(a.run_id, a.slot->id);
  auto again = queue.Next(1);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->run_id, a.run_id);
}

}  // namespace
}  // namespace chainlab
