#include "master/worker_pool.h"

#include <algorithm>

namespace chainlab {

Worker* WorkerPool::Find(const std::string& identity) {
  auto it = connected_.find(identity);
  return it == connected_.end() ? nullptr : &it->second;
}

bool WorkerPool::Join(const std::string& identity, const WorkerRecord& record, Worker::Clock::time_point now) {
  const bool known = connected_.count(identity) > 0;
  Worker& worker = connected_[identity];
  worker.identity = identity;
  worker.record = record;
  worker.last_seen = now;
  return !known;
}

void WorkerPool::Remove(const std::string& identity) { connected_.erase(identity); }

int WorkerPool::TotalSlots() const {
  int slots = 0;
  for (const auto& [identity, worker] : connected_) slots += worker.slots();
  return slots;
}

Worker* WorkerPool::ChooseVerifier(const std::vector<std::string>& answered, int prefetch, bool* alone) {
  *alone = false;
  auto answered_by = [&](const Worker& w) {
    return std::find(answered.begin(), answered.end(), w.record.worker_id) != answered.end();
  };
  // Hosts and groups of the workers that answered.
  std::set<std::string> hosts, groups;
  for (const auto& [identity, w] : connected_) {
    if (answered_by(w)) {
      hosts.insert(w.record.host);
      groups.insert(w.record.group);
    }
  }
  Worker* best = nullptr;
  int best_score = -1;
  for (auto& [identity, w] : connected_) {
    if (answered_by(w) || w.in_flight > w.slots() * (1 + prefetch)) continue;
    // 3: another host; 2: another `chainlab worker` on a host that answered; 1: another process.
    const int score = !hosts.count(w.record.host)                                 ? 3
                      : (w.record.group.empty() || !groups.count(w.record.group)) ? 2
                                                                                  : 1;
    if (score > best_score) {
      best = &w;
      best_score = score;
    }
  }
  if (best != nullptr) return best;
  if (connected_.size() == 1) {  // alone: the one evaluator there is answers again
    Worker& only = connected_.begin()->second;
    if (answered_by(only) && only.in_flight <= only.slots() * (1 + prefetch)) {
      *alone = true;
      return &only;
    }
  }
  return nullptr;
}

bool WorkerPool::CanVerify(const std::vector<std::string>& answered) const {
  if (connected_.size() == 1) return true;  // alone: it answers again
  return std::any_of(connected_.begin(), connected_.end(), [&](const auto& entry) {
    return std::find(answered.begin(), answered.end(), entry.second.record.worker_id) == answered.end();
  });
}

void WorkerPool::MarkCutOff(const Worker& worker) {
  cut_identities_.insert(worker.identity);
  MarkCutOff(worker.record.worker_id, worker.record.public_key);
}

void WorkerPool::MarkCutOff(const std::string& worker_id, const std::string& public_key) {
  cut_ids_.insert(worker_id);
  if (!public_key.empty()) cut_keys_.insert(public_key);
}

}  // namespace chainlab
