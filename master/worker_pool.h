// The workers the scheduler knows: the connected ones (by ZeroMQ routing id), what each holds and
// how it behaved since the last record, and the ones it cut off (docs/verification.md). No sockets
// and no clocks of its own: the scheduler passes the time in.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/result_rules.h"
#include "master/worker_conduct.h"
#include "store/store.h"

namespace chainlab {

struct Worker {
  using Clock = std::chrono::steady_clock;
  std::string identity;  // ZeroMQ routing id
  WorkerRecord record;   // id, host, group, pid, capacity, null evaluator, CURVE key
  Clock::time_point last_seen, last_sent;
  int in_flight = 0;
  WorkerConduct conduct;
  WorkerCounts counts;  // since the last record (store.h)
  int slots() const { return record.capacity; }
};

class WorkerPool {
 public:
  // The connected worker with this routing id, or nullptr.
  Worker* Find(const std::string& identity);
  // Adds or refreshes the worker of `identity` (a repeated hello keeps what it holds); true if new.
  bool Join(const std::string& identity, const WorkerRecord& record, Worker::Clock::time_point now);
  // Forgets a connected worker (the caller has taken its leases back).
  void Remove(const std::string& identity);

  std::map<std::string, Worker>& connected() { return connected_; }
  const std::map<std::string, Worker>& connected() const { return connected_; }
  int size() const { return static_cast<int>(connected_.size()); }
  int TotalSlots() const;

  // The connected worker, with room for one more item, most different from every worker in
  // `answered` (worker ids): another host first, then another `chainlab worker` (group), then any
  // other evaluator; nullptr if none has room. A confirmation may be queued one item beyond a
  // worker's room (in_flight <= slots * (1 + prefetch)): the worker evaluates it before the
  // speculative items it holds, so the run waits one evaluation at most. With `alone` set, the only
  // connected worker is one of `answered` (it is asked again).
  Worker* ChooseVerifier(const std::vector<std::string>& answered, int prefetch, bool* alone);
  // Whether any connected worker could give that answer once it has room (ChooseVerifier's choice
  // without the room): false means the evaluation waits for a worker to connect.
  bool CanVerify(const std::vector<std::string>& answered) const;

  // Cut-off workers: their worker ids, CURVE keys and routing ids are refused from then on.
  void MarkCutOff(const Worker& worker);
  void MarkCutOff(const std::string& worker_id, const std::string& public_key);  // from the database
  bool IsCutOffIdentity(const std::string& identity) const { return cut_identities_.count(identity) > 0; }
  bool IsCutOffWorker(const std::string& worker_id) const { return cut_ids_.count(worker_id) > 0; }
  bool IsCutOffKey(const std::string& key) const { return !key.empty() && cut_keys_.count(key) > 0; }
  const std::set<std::string>& cut_off_keys() const { return cut_keys_; }

 private:
  std::map<std::string, Worker> connected_;  // routing id -> worker
  std::set<std::string> cut_identities_, cut_ids_, cut_keys_;
};

}  // namespace chainlab
