// The scheduler (scheduler_impl.h): what goes to which worker: confirmations first, then the run queue (mandatory, then
// speculative); each item given is a lease in the book (master/lease_book.h).
#include "master/scheduler_impl.h"

namespace chainlab::scheduling {

int Scheduler::SpeculationLimit(int room) const {
  if (speculation_ != kSpeculationAuto) return speculation_;
  const int active = std::max(1, queue_.active());
  return std::clamp((room + active - 1) / active, 1, kMaxSpeculation);
}

void Scheduler::AddItem(wire::EvaluationRequest* request, int run_id, const RunPipeline::Slot& slot, bool speculative) {
  wire::EvaluationItem* item = request->add_items();
  const PendingEvaluation& p = slot.pending;
  const RunState& run = queue_.run(run_id).state();
  const auto v = static_cast<std::size_t>(run.variant);
  ToWire(run.morphology, p.genome, p.target_distance, p.steps, p.seed, wire_rules_[v], &wire_models_[v], slot.id,
         static_cast<std::uint64_t>(run_id), item);
  item->set_model_fingerprint(variant_fingerprints_[v]);
  item->set_speculative(speculative);
}

Clock::time_point Scheduler::LeaseDeadline(const RunPipeline::Slot& slot) const {
  return Clock::now() + FromSeconds(options_.lease_base_seconds + options_.lease_per_step_seconds * slot.pending.steps);
}

void Scheduler::DispatchConfirmations(int prefetch, std::map<RoutingId, wire::Envelope>& requests) {
  // The machines in an undecided dispute with another (or in an evaluation set aside) may not
  // confirm themselves meanwhile.
  std::set<Machine> disputed_machines;
  auto note_disputed = [&](int run_id, std::uint64_t id) {
    const RunPipeline::Slot* slot = queue_.run(run_id).Find(id);
    if (slot == nullptr || slot->result || slot->answers.size() < 2) return;
    std::set<Machine> machines;
    for (const Answer& a : slot->answers) machines.insert(a.machine);
    if (machines.size() >= 2 && Disputed(slot->answers)) disputed_machines.insert(machines.begin(), machines.end());
  };
  for (const auto& [run_id, id] : book_.wanted()) note_disputed(run_id, id);
  for (const auto& [id, wait] : waits_) note_disputed(wait.run_id, id);
  pool_.SetDisputedMachines(std::move(disputed_machines));
  // Each wanted entry is taken out of the book; those still waiting for a worker go back in line.
  for (const auto& [run_id, id] : book_.TakeWanted()) {
    const RunPipeline::Slot* slot = queue_.run(run_id).Find(id);
    if (slot == nullptr || slot->stage() != SlotStage::kWantsAnswer) {  // voided or decided since (or set aside)
      if (slot == nullptr || slot->stage() != SlotStage::kSetAside) waits_.erase(id);
      continue;
    }
    // Who answered it, and who holds it now: the next answer must come from someone else.
    std::vector<Answer> answered = slot->answers;
    const bool disputed = Disputed(slot->answers);
    for (const RoutingId& holder : book_.Holders(id)) {
      if (Worker* w = pool_.Find(holder)) answered.push_back(SourceOf(*w));
    }
    if (book_.ConfirmationLeased(id)) continue;  // one more answer is on its way already
    bool lone = false;
    Worker* confirmer = pool_.ChooseConfirmer(answered, disputed, confirm_rules_, book_, prefetch, &lone);
    if (confirmer == nullptr) {
      book_.WantConfirmation(run_id, id);
      if (!pool_.CanConfirm(answered, disputed, confirm_rules_)) NoteWait(run_id, id, *slot);
      else waits_.erase(id);  // an eligible worker is busy: a queue, not a wait
      continue;
    }
    waits_.erase(id);
    wire::EvaluationRequest* request = requests[confirmer->routing_id].mutable_request();
    // A confirmation holds its run up: the worker evaluates it before the items it holds ahead.
    AddItem(request, run_id, *slot, /*speculative=*/false);
    book_.Dispatch(id, run_id, confirmer->routing_id, confirmer->id(), LeaseDeadline(*slot),
                   LeaseBook::Kind::kConfirmation, lone);
  }
}

void Scheduler::NoteWait(int run_id, std::uint64_t id, const RunPipeline::Slot& slot) {
  if (waits_.count(id) > 0) return;
  std::vector<std::string> machines;
  const bool disputed = Disputed(slot.answers);
  for (const Answer& a : slot.answers) {
    const std::string name = a.machine.str() + (a.key.empty() ? "" : " (key " + a.key.str().substr(0, 8) + "...)");
    if (std::find(machines.begin(), machines.end(), name) == machines.end()) machines.push_back(name);
  }
  std::string names;
  for (const std::string& m : machines) names += (names.empty() ? "" : " and ") + m;
  std::string what;
  if (machines.size() == 1 && !confirm_rules_.lone_machine_confirms) {  // two machines must confirm
    what = std::string(disputed ? "a second machine to decide between the answers" : "a second machine to confirm") +
           " (the answers so far came from " + names +
           "): connect a worker from another machine, or set scheduler.confirm_machines = 1";
  } else if (!disputed) {
    what = "a machine other than " + names + " to confirm its answer";
  } else if (machines.size() >= 2) {
    what = "a third machine (other than " + names + ") to decide between their answers";
  } else {
    what = "another worker of machine " + names + " to decide between its workers' answers";
  }
  waits_[id] = Wait{run_id, UnixSeconds(), what};
  spdlog::warn("run {} waits for {}", run_id, what);
}

std::string Scheduler::Waiting() const {
  std::string out;
  if (!AllDone() && pool_.size() == 0) out = "no worker connected (since " + ClockTime(no_workers_since_) + ")";
  if (waits_.empty()) return out;
  std::set<int> runs;
  const Wait* first = nullptr;
  for (const auto& [id, wait] : waits_) {
    runs.insert(wait.run_id);
    if (first == nullptr || wait.since_unix < first->since_unix) first = &wait;
  }
  out += (out.empty() ? "" : "; ") + std::to_string(runs.size()) + (runs.size() == 1 ? " run waits" : " runs wait") +
         " for " + first->what + " (run " + std::to_string(first->run_id) + ", since " +
         ClockTime(first->since_unix) + ")";
  return out;
}

void Scheduler::Dispatch() {
  if (pool_.size() == 0) return;
  // Prefetch only while there are runs enough for the workers' whole capacity to hold that many:
  // near the end of a campaign, items queued at one worker would wait there while another idles.
  const int capacity = pool_.TotalCapacity();
  const int prefetch = std::clamp(queue_.active() / std::max(1, capacity) - 1, 0, options_.prefetch);
  const int limit = SpeculationLimit(capacity * (1 + prefetch));
  limit_ = limit;
  std::map<RoutingId, wire::Envelope> requests;
  if (!book_.wanted().empty()) DispatchConfirmations(prefetch, requests);
  bool exhausted = false;
  for (auto& [routing_id, worker] : pool_.connected()) {
    wire::EvaluationRequest* request = requests[routing_id].mutable_request();
    const int room = std::min(worker.capacity() * (1 + prefetch) - book_.InFlight(routing_id), options_.max_batch);
    for (int added = 0; added < room && !exhausted; ++added) {
      std::optional<RunQueue::Item> item = queue_.Next(limit);
      if (!item) {
        exhausted = true;  // nothing left to dispatch for anyone
        break;
      }
      AddItem(request, item->run_id, *item->slot, item->slot->speculative);
      book_.Dispatch(item->slot->id, item->run_id, routing_id, worker.id(), LeaseDeadline(*item->slot),
                     LeaseBook::Kind::kFirst);
    }
  }
  for (auto& [routing_id, envelope] : requests) {
    if (envelope.request().items_size() > 0) SendTo(routing_id, envelope);
  }
}

}  // namespace chainlab::scheduling
