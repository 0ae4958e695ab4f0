#include "master/worker_pool.h"

#include <algorithm>

#include "common/net_address.h"

namespace chainlab {

Worker* WorkerPool::Find(const RoutingId& routing_id) {
  auto it = connected_.find(routing_id);
  return it == connected_.end() ? nullptr : &it->second;
}

bool WorkerPool::Join(const RoutingId& routing_id, const WorkerRecord& record, Worker::Clock::time_point now) {
  const bool known = connected_.count(routing_id) > 0;
  Worker& worker = connected_[routing_id];
  worker.routing_id = routing_id;
  worker.record = record;
  worker.machine = MachineOf(record.peer_address);
  worker.last_seen = now;
  return !known;
}

Machine WorkerPool::MachineOf(const std::string& peer_address) const {
  return Machine(MachineOfAddress(peer_address, own_addresses_));
}

void WorkerPool::Remove(const RoutingId& routing_id) { connected_.erase(routing_id); }

int WorkerPool::TotalCapacity() const {
  int capacity = 0;
  for (const auto& [routing_id, worker] : connected_) capacity += worker.capacity();
  return capacity;
}

Answer SourceOf(const Worker& worker) {
  Answer a;
  a.worker = worker.id();
  a.machine = worker.machine;
  a.key = worker.key();
  return a;
}

const Worker* WorkerPool::Pick(const std::vector<Answer>& answered, bool disputed, const ConfirmRules& rules,
                               const LeaseBook* leases, int prefetch, bool* lone) const {
  *lone = false;
  const bool keys_name_machines = rules.keys_name_machines;
  auto other_machine = [&](const Worker& w) {
    const Answer me = SourceOf(w);
    return std::all_of(answered.begin(), answered.end(),
                       [&](const Answer& a) { return OtherMachines(me, a, keys_name_machines); });
  };
  const bool another_connected = std::any_of(connected_.begin(), connected_.end(),
                                             [&](const auto& entry) { return other_machine(entry.second); });
  bool one_machine = true;
  for (const Answer& a : answered) {
    for (const Answer& b : answered) one_machine = one_machine && !OtherMachines(a, b, keys_name_machines);
  }
  auto culprit_answered = [&](const Worker& w) {
    const Culprit culprit = SourceOf(w).Culprit();
    return std::any_of(answered.begin(), answered.end(), [&](const Answer& a) { return a.Culprit() == culprit; });
  };
  // Another worker of this machine that has not answered: the evaluation waits for it (if it is
  // busy) rather than asking one that answered (which would confirm only itself).
  const bool fresh_connected = std::any_of(connected_.begin(), connected_.end(),
                                           [&](const auto& entry) { return !culprit_answered(entry.second); });
  std::set<std::string> groups;
  for (const auto& [routing_id, w] : connected_) {
    for (const Answer& a : answered) {
      if (a.worker == w.id()) groups.insert(w.record.group);
    }
  }
  const Worker* best = nullptr;
  int best_score = -1;
  for (const auto& [routing_id, w] : connected_) {
    if (leases != nullptr && leases->InFlight(routing_id) > w.capacity() * (1 + prefetch)) continue;
    const bool worker_answered =
        std::any_of(answered.begin(), answered.end(), [&](const Answer& a) { return a.worker == w.id(); });
    int score;
    if (other_machine(w)) score = 5;                     // another machine: it confirms
    else if (another_connected || !one_machine) continue;  // wait for one (a third, if disputed)
    else if (!rules.lone_machine_confirms) continue;        // two machines must confirm: wait for one
    else if (disputed_machines_.count(SourceOf(w).machine)) continue;  // contradicted: it waits for another
    else if (!culprit_answered(w)) score = (w.record.group.empty() || !groups.count(w.record.group)) ? 4 : 3;
    else if (disputed || fresh_connected) continue;  // asking one that answered again decides nothing
    else score = worker_answered ? 1 : 2;
    if (score > best_score) {
      best = &w;
      best_score = score;
    }
  }
  *lone = best != nullptr && best_score < 5;
  return best;
}

Worker* WorkerPool::ChooseConfirmer(const std::vector<Answer>& answered, bool disputed, const ConfirmRules& rules,
                                    const LeaseBook& leases, int prefetch, bool* lone) {
  return const_cast<Worker*>(Pick(answered, disputed, rules, &leases, prefetch, lone));
}

bool WorkerPool::CanConfirm(const std::vector<Answer>& answered, bool disputed, const ConfirmRules& rules) const {
  bool lone = false;
  return Pick(answered, disputed, rules, nullptr, 0, &lone) != nullptr;
}

std::vector<RoutingId> WorkerPool::SameCulprit(const Answer& source) const {
  const Culprit culprit = source.Culprit();
  std::vector<RoutingId> out;
  for (const auto& [routing_id, w] : connected_) {
    if (SourceOf(w).Culprit() == culprit) out.push_back(routing_id);
  }
  return out;
}

void WorkerPool::MarkCutOff(const Worker& worker) {
  cut_routing_ids_.insert(worker.routing_id);
  MarkCutOff(worker.id(), worker.key(), worker.machine);
}

void WorkerPool::MarkCutOff(const WorkerId& worker_id, const PublicKey& public_key, const Machine& machine) {
  cut_ids_.insert(worker_id);
  if (!public_key.empty()) cut_keys_.insert({public_key, machine});
}

void WorkerPool::LiftCutOff(const WorkerId& worker_id, const PublicKey& public_key, const Machine& machine) {
  cut_ids_.erase(worker_id);
  if (!public_key.empty()) cut_keys_.erase({public_key, machine});
}

}  // namespace chainlab
