#include "master/run_queue.h"

namespace chainlab {

RunQueue::RunQueue(const CampaignConfig& config, VerifyPolicy policy, std::vector<RunState> runs)
    : queued_(runs.size(), false) {
  for (int v = 0; v < config.variant_count(); ++v) variant_configs_.push_back(VariantConfig(config, v));
  runs_.reserve(runs.size());
  for (RunState& state : runs) {
    const CampaignConfig& variant = variant_configs_[static_cast<std::size_t>(state.variant)];
    runs_.emplace_back(variant, policy, std::move(state));
  }
  for (const RunPipeline& run : runs_) {
    if (run.done()) ++done_;
    else Ready(run.run_id());
  }
}

std::vector<int> RunQueue::FinishSpentRuns() {
  std::vector<int> finished;
  for (RunPipeline& run : runs_) {
    if (run.FinishIfSpent()) {
      ++done_;
      finished.push_back(run.run_id());
    }
  }
  return finished;
}

void RunQueue::Ready(int run_id, bool front) {
  if (queued_[static_cast<std::size_t>(run_id)]) return;
  queued_[static_cast<std::size_t>(run_id)] = true;
  if (front) mandatory_.push_front(run_id);
  else mandatory_.push_back(run_id);
}

std::optional<RunQueue::Item> RunQueue::Next(int limit) {
  while (!mandatory_.empty()) {
    const int run_id = mandatory_.front();
    mandatory_.pop_front();
    queued_[static_cast<std::size_t>(run_id)] = false;
    RunPipeline& run = runs_[static_cast<std::size_t>(run_id)];
    if (run.done()) continue;
    RunPipeline::Slot* slot = run.Mandatory();
    if (run.done()) {  // its budget was spent exactly at the last result
      ++done_;
      continue;
    }
    if (slot == nullptr) continue;  // already held by a worker
    slot->MoveTo(SlotStage::kComputing);
    return Item{run_id, slot};
  }
  if (limit <= 1 || runs_.empty()) return std::nullopt;
  // Speculation: one pass round-robin from the cursor; the first run that can take one more.
  for (std::size_t visited = 0; visited < runs_.size(); ++visited) {
    RunPipeline& run = runs_[cursor_];
    cursor_ = (cursor_ + 1) % runs_.size();
    if (run.done() || run.window() == 0) continue;  // a run with no window has mandatory work queued
    RunPipeline::Slot* slot = run.Undispatched();
    if (slot == nullptr) slot = run.Speculate(limit);
    if (slot == nullptr) continue;
    slot->MoveTo(SlotStage::kComputing);
    return Item{run.run_id(), slot};
  }
  return std::nullopt;
}

RunPipeline::Outcome RunQueue::Offer(int run_id, std::uint64_t id, const Answer& answer,
                                     const RunPipeline::OnApplied& on_applied, const ConfirmRules& rules) {
  RunPipeline& run = runs_[static_cast<std::size_t>(run_id)];
  RunPipeline::Outcome outcome = run.Offer(id, answer, on_applied, rules);
  if (outcome.finished) ++done_;
  else if (outcome.applied > 0) Ready(run_id);

  return outcome;
}

std::vector<std::pair<int, std::uint64_t>> RunQueue::ForgetAnswersOf(const WorkerId& worker) {
  std::vector<std::pair<int, std::uint64_t>> wanting;
  for (RunPipeline& run : runs_) {
    if (run.done()) continue;
    for (std::uint64_t id : run.ForgetAnswersOf(worker)) wanting.push_back({run.run_id(), id});
    if (run.Undispatched() != nullptr) Ready(run.run_id(), /*front=*/true);
  }
  return wanting;
}

void RunQueue::Release(int run_id, std::uint64_t id) {
  RunPipeline& run = runs_[static_cast<std::size_t>(run_id)];
  run.Release(id);
  if (!run.done()) Ready(run_id, /*front=*/true);
}

}  // namespace chainlab
