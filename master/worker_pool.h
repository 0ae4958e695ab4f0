// The workers the scheduler knows: the connected ones (by ZeroMQ routing id) and how each behaved
// since the last record, and the ones it cut off (docs/verification.md). What each holds is in the
// lease book (master/lease_book.h). A worker's
// machine is the address its connection came from, not the host it names itself. No sockets
// and no clocks of its own: the scheduler passes the time in.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/net_address.h"
#include "common/result_rules.h"
#include "master/identities.h"
#include "master/lease_book.h"
#include "master/verification.h"
#include "master/worker_conduct.h"
#include "store/store.h"

namespace chainlab {

struct Worker {
  using Clock = std::chrono::steady_clock;
  RoutingId routing_id;  // its connection
  WorkerRecord record;   // id, host, group, pid, capacity, null evaluator, CURVE key (the store's strings)
  Machine machine;       // WorkerPool::MachineOf its connection's address
  Clock::time_point last_seen, last_sent;
  WorkerConduct conduct;
  WorkerCounts counts;  // since the last record (store.h)
  WorkerId id() const { return WorkerId(record.worker_id); }
  PublicKey key() const { return PublicKey(record.public_key); }  // empty in plaintext
  int capacity() const { return record.capacity; }                // evaluations it computes at once (its Hello's)
};

// Who `worker` is, as verification counts it: an Answer without a result (worker id, machine, key).
Answer SourceOf(const Worker& worker);

class WorkerPool {
 public:
  // The connected worker with this routing id, or nullptr.
  Worker* Find(const RoutingId& routing_id);
  // The addresses of the master's own interfaces (OwnAddresses, common/host.h): a worker connecting
  // from one of them is of the master's machine, as a loopback one is. Set before the first Join.
  void SetOwnAddresses(std::set<std::string> addresses) { own_addresses_ = std::move(addresses); }
  // The machine a connection from `peer_address` is of (MachineOfAddress with the own addresses).
  Machine MachineOf(const std::string& peer_address) const;
  // Whether a connection from `peer_address` comes from the master's own machine.
  bool IsOwnMachine(const std::string& peer_address) const { return MachineOf(peer_address).str() == kOwnMachine; }

  // Adds or refreshes the worker of `routing_id` (a repeated hello keeps what it holds); true if new.
  bool Join(const RoutingId& routing_id, const WorkerRecord& record, Worker::Clock::time_point now);
  // Forgets a connected worker (the caller has taken its leases back).
  void Remove(const RoutingId& routing_id);

  std::map<RoutingId, Worker>& connected() { return connected_; }
  const std::map<RoutingId, Worker>& connected() const { return connected_; }
  int size() const { return static_cast<int>(connected_.size()); }
  int TotalCapacity() const;  // the connected workers' capacities, summed

  // The connected worker, with room for one more item, to give a confirmation of an evaluation
  // that the workers of `answered` (Answers without results: SourceOf) answered or hold, under the
  // rules of master/verification.h:
  //   - a worker of another machine than every one of them, whenever one is connected (if all such
  //     are busy: nullptr, the evaluation queues for them);
  //   - with none connected (the machine is alone: `*lone` set), only where a lone machine may
  //     confirm itself (rules.lone_machine_confirms), and only if the answers so far come from one
  //     machine: a worker of that machine that has not answered (another `chainlab worker`
  //     first, then another evaluator process; if all such are busy: nullptr), or, for an undisputed
  //     answer and only when every connected worker has answered, one that has (asked again);
  //   - a disputed answer (`disputed`: two answers differ) from two machines waits for a third one.
  // `rules`: as for Decide. A confirmation may be queued one item beyond a worker's room (what it
  // holds in `leases` at most capacity * (1 + prefetch)): the worker evaluates it before the
  // speculative items it holds, so the run waits one evaluation at most.
  Worker* ChooseConfirmer(const std::vector<Answer>& answered, bool disputed, const ConfirmRules& rules,
                          const LeaseBook& leases, int prefetch, bool* lone);
  // The machines (MachineOfAddress) in an undecided dispute with another machine, or in an
  // evaluation set aside: ChooseConfirmer never lets one of them confirm itself (a lone machine's
  // self-confirmation is for a machine nobody has contradicted). The scheduler sets it before it
  // dispatches confirmations.
  void SetDisputedMachines(std::set<Machine> machines) { disputed_machines_ = std::move(machines); }
  // Whether any connected worker could give that confirmation once it has room (ChooseConfirmer's
  // choice without the room): false means the evaluation waits for a worker, or a machine, to connect.
  bool CanConfirm(const std::vector<Answer>& answered, bool disputed, const ConfirmRules& rules) const;

  // The connected workers (routing ids) that are cut off with `culprit` (an Answer's worker, key and
  // machine) for the same answer: with a CURVE key every connection of that key from that machine,
  // without one the worker alone.
  std::vector<RoutingId> SameCulprit(const Answer& culprit) const;

  // Cut-off workers: their worker ids and routing ids are refused from then on, and with CURVE the
  // pair (key, machine): the same key from other machines is still let in (CheckHello,
  // master/admission.h, reads the two lists).
  void MarkCutOff(const Worker& worker);
  // `machine`: MachineOfAddress of its connection (for a worker read back from the database, or gone).
  void MarkCutOff(const WorkerId& worker_id, const PublicKey& public_key, const Machine& machine);
  // Lifts a cut-off (an operator's: `chainlab forgive`): `worker_id` and, with a key, the pair
  // (public_key, machine) are let in again. Connections refused before stay refused (a worker
  // reconnects with a new routing id).
  void LiftCutOff(const WorkerId& worker_id, const PublicKey& public_key, const Machine& machine);
  bool IsCutOffRoutingId(const RoutingId& routing_id) const { return cut_routing_ids_.count(routing_id) > 0; }
  const std::set<WorkerId>& cut_off_ids() const { return cut_ids_; }
  const std::set<std::pair<PublicKey, Machine>>& cut_off_keys() const { return cut_keys_; }

 private:
  std::map<RoutingId, Worker> connected_;
  // Picks ChooseConfirmer's worker, one with room by `leases`; with `leases` null, any connected one
  // (CanConfirm).
  const Worker* Pick(const std::vector<Answer>& answered, bool disputed, const ConfirmRules& rules,
                     const LeaseBook* leases, int prefetch, bool* lone) const;

  std::set<std::string> own_addresses_;  // SetOwnAddresses
  std::set<RoutingId> cut_routing_ids_;
  std::set<WorkerId> cut_ids_;
  std::set<Machine> disputed_machines_;  // SetDisputedMachines
  std::set<std::pair<PublicKey, Machine>> cut_keys_;
};

}  // namespace chainlab
