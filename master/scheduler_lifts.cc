// The scheduler (scheduler_impl.h): cut-offs an operator lifted with `chainlab forgive`
// (docs/verification.md, "Lifting a cut-off"), read from the cut_off_lifts table at start and then
// every kAllowListPollSeconds, as the allow-list is.
#include "master/scheduler_impl.h"

namespace chainlab::scheduling {

Status Scheduler::LoadCutOffLifts() {
  auto lifts = store_.CutOffLifts();
  if (!lifts.ok()) return lifts.status();
  // Already in effect: a lifted worker's row is not 'cut_off', so LoadCutOffWorkers left it out (and
  // a worker cut off again after its lift is cut off now: an old lift must not undo that).
  if (!lifts.value().empty()) lifts_seen_ = lifts.value().back().id;
  return Status::Ok();
}

void Scheduler::WatchCutOffLifts() {
  auto lifts = store_.CutOffLifts(lifts_seen_);
  if (!lifts.ok()) {
    spdlog::error("cannot read the lifted cut-offs ({}): trying again in {} s", lifts.status().message(),
                  kAllowListPollSeconds);
    return;
  }
  for (const CutOffLift& lift : lifts.value()) {
    lifts_seen_ = lift.id;
    pool_.LiftCutOff(WorkerId(lift.worker_id), PublicKey(lift.public_key), Machine(lift.machine));
    if (zap_ && !lift.public_key.empty()) zap_->Undeny(PublicKey(lift.public_key), Machine(lift.machine));
    spdlog::warn("cut-off of worker {} lifted by the operator ({}{}){}: it is let in again", lift.worker_id,
                 "machine " + lift.machine, lift.public_key.empty() ? "" : ", key " + lift.public_key,
                 lift.note.empty() ? "" : ": " + lift.note);
  }
}

}  // namespace chainlab::scheduling
