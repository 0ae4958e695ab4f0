// Every run of the campaign, and what the scheduler dispatches next (docs/speculation.md):
//   1. mandatory first: the next evaluation of any run whose next evaluation is not held by a
//      worker, in the order they became ready (a lost lease goes to the front);
//   2. then speculative work, only with slots that would otherwise idle: children predicted ahead,
//      shared round-robin among the runs that are not done, each run's window (mandatory plus
//      predicted) at most `limit` evaluations.
// So a campaign with more runs than slots never speculates (there is always mandatory work), and
// a campaign with fewer spreads its spare slots over the runs it has. No I/O and no clocks.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "campaign/campaign_config.h"
#include "master/run_pipeline.h"

namespace chainlab {

class RunQueue {
 public:
  // REQUIRES: runs[i].run_id == i. Each run climbs in its variant's config (VariantConfig), which
  // the queue keeps.
  RunQueue(const CampaignConfig& config, VerifyPolicy policy, std::vector<RunState> runs);

  // The config variant `v` runs under (VariantConfig of the campaign's).
  const CampaignConfig& variant_config(int v) const { return variant_configs_[static_cast<std::size_t>(v)]; }

  // Moves every run whose budget is already spent to kDone; returns their ids (to record).
  std::vector<int> FinishSpentRuns();

  struct Item {
    int run_id;
    RunPipeline::Slot* slot;  // valid until the run's next Offer or Release
  };
  // The next evaluation to dispatch, marked dispatched; nullopt if there is none (no mandatory
  // work, and no run can evaluate ahead within `limit`). limit 1: no speculation.
  std::optional<Item> Next(int limit);

  // A result for evaluation `id` of run `run_id` (see RunPipeline::Offer); the run's next
  // evaluation becomes mandatory work if it needs a worker.
  RunPipeline::Outcome Offer(int run_id, std::uint64_t id, const Answer& answer,
                             const RunPipeline::OnApplied& on_applied, const ConfirmRules& rules = {});
  // Drops the unapplied answers of a cut-off worker in every run (RunPipeline::ForgetAnswersOf);
  // returns (run, slot) pairs that want one more answer. Runs left needing a worker are queued.
  std::vector<std::pair<int, std::uint64_t>> ForgetAnswersOf(const WorkerId& worker);
  // Evaluation `id` of run `run_id` is no longer held by a worker: it is dispatched again (first,
  // if it is the run's next one).
  void Release(int run_id, std::uint64_t id);

  RunPipeline& run(int run_id) { return runs_[static_cast<std::size_t>(run_id)]; }
  const std::vector<RunPipeline>& runs() const { return runs_; }
  int size() const { return static_cast<int>(runs_.size()); }
  int done() const { return done_; }
  int active() const { return size() - done_; }

 private:
  std::vector<CampaignConfig> variant_configs_;  // (filled before runs_, which refer to them, and never changed)
  // Queues the run as mandatory work if its next evaluation needs a worker.
  void Ready(int run_id, bool front = false);

  std::vector<RunPipeline> runs_;
  std::deque<int> mandatory_;  // runs whose next evaluation may need a worker (checked when popped)
  std::vector<bool> queued_;   // run_id -> in mandatory_
  std::size_t cursor_ = 0;     // round-robin position of the speculation phase
  int done_ = 0;
};

}  // namespace chainlab
