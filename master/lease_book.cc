#include "master/lease_book.h"

#include <algorithm>
#include <utility>

namespace chainlab {

LeaseBook::LeaseBook(Clock::duration voided_memory, Clock::duration former_memory)
    : voided_memory_(voided_memory), former_memory_(former_memory) {}

// -------------------------------------------------------------------------------------------------
// Transitions

void LeaseBook::Dispatch(std::uint64_t id, int run_id, const RoutingId& holder, const WorkerId& holder_id,
                         Clock::time_point deadline, Kind kind, bool lone) {
  leases_.emplace(id, Lease{id, run_id, holder, deadline, kind, lone});
  Holder& h = holders_[holder];
  h.worker_id = holder_id;
  ++h.in_flight;
}

void LeaseBook::AnswerReceived(std::uint64_t id, const RoutingId& holder) { Erase(Find(id, holder)); }

LeaseBook::Lease LeaseBook::Release(std::uint64_t id, const RoutingId& holder, Clock::time_point now) {
  return Unlease(Find(id, holder), now);
}

std::vector<LeaseBook::Lease> LeaseBook::Expire(Clock::time_point now) {
  std::vector<Lease> ended;
  for (auto it = leases_.begin(); it != leases_.end();) {
    if (now >= it->second.deadline) ended.push_back(Unlease(it++, now));
    else ++it;
  }
  return ended;
}

std::vector<LeaseBook::Lease> LeaseBook::WorkerGone(const RoutingId& holder, Clock::time_point now) {
  std::vector<Lease> ended;
  for (auto it = leases_.begin(); it != leases_.end();) {
    if (it->second.holder == holder) ended.push_back(Unlease(it++, now));
    else ++it;
  }
  cancels_.erase(holder);
  return ended;
}

int LeaseBook::Void(int run_id, std::uint64_t id, Clock::time_point now) {
  int ended = 0;
  auto [begin, end] = leases_.equal_range(id);
  while (begin != end) {
    cancels_[begin->second.holder].push_back(id);
    Erase(begin++);
    ++ended;
  }
  if (ended > 0) voided_[id] = Voided{run_id, now + voided_memory_};
  return ended;
}

std::map<RoutingId, std::vector<std::uint64_t>> LeaseBook::TakeCancels() { return std::exchange(cancels_, {}); }

void LeaseBook::WantConfirmation(int run_id, std::uint64_t id) { wanted_.push_back({run_id, id}); }

std::deque<LeaseBook::Wanted> LeaseBook::TakeWanted() { return std::exchange(wanted_, {}); }

void LeaseBook::ForgetOld(Clock::time_point now) {
  std::erase_if(voided_, [&](const auto& entry) { return now >= entry.second.forget_at; });
  std::erase_if(former_, [&](const auto& entry) { return now >= entry.second.forget_at; });
}

void LeaseBook::RenameHolder(const RoutingId& holder, const WorkerId& holder_id) {
  if (auto it = holders_.find(holder); it != holders_.end()) it->second.worker_id = holder_id;
}

LeaseBook::LeaseMap::iterator LeaseBook::Find(std::uint64_t id, const RoutingId& holder) {
  auto [begin, end] = leases_.equal_range(id);
  for (auto it = begin; it != end; ++it) {
    if (it->second.holder == holder) return it;
  }
  return leases_.end();
}

LeaseBook::Lease LeaseBook::Unlease(LeaseMap::iterator lease, Clock::time_point now) {
  Lease ended = lease->second;
  Former& former = former_[ended.id];
  former.worker_ids.push_back(holders_.at(ended.holder).worker_id);
  former.forget_at = now + former_memory_;
  if (ended.kind == Kind::kConfirmation) wanted_.push_front({ended.run_id, ended.id});
  Erase(lease);
  return ended;
}

void LeaseBook::Erase(LeaseMap::iterator lease) {
  auto holder = holders_.find(lease->second.holder);
  if (--holder->second.in_flight == 0) holders_.erase(holder);
  leases_.erase(lease);
}

// -------------------------------------------------------------------------------------------------
// Queries

const LeaseBook::Lease* LeaseBook::Held(std::uint64_t id, const RoutingId& holder) const {
  auto [begin, end] = leases_.equal_range(id);
  for (auto it = begin; it != end; ++it) {
    if (it->second.holder == holder) return &it->second;
  }
  return nullptr;
}

LeaseBook::Standing LeaseBook::StandingOf(std::uint64_t id, const RoutingId& holder, const WorkerId& holder_id) const {
  if (Held(id, holder) != nullptr) return Standing::kHeld;
  if (voided_.count(id) > 0) return Standing::kVoided;
  if (auto former = former_.find(id); former != former_.end()) {
    const std::vector<WorkerId>& ids = former->second.worker_ids;
    if (std::find(ids.begin(), ids.end(), holder_id) != ids.end()) return Standing::kFormerlyHeld;
  }
  return Standing::kNeverGiven;
}

int LeaseBook::InFlight(const RoutingId& holder) const {
  auto it = holders_.find(holder);
  return it == holders_.end() ? 0 : it->second.in_flight;
}

std::vector<RoutingId> LeaseBook::Holders(std::uint64_t id) const {
  std::vector<RoutingId> out;
  auto [begin, end] = leases_.equal_range(id);
  for (auto it = begin; it != end; ++it) out.push_back(it->second.holder);
  return out;
}

bool LeaseBook::ConfirmationLeased(std::uint64_t id) const {
  auto [begin, end] = leases_.equal_range(id);
  return std::any_of(begin, end, [](const auto& entry) { return entry.second.kind == Kind::kConfirmation; });
}

std::string LeaseBook::CheckInvariants() const {
  std::map<RoutingId, int> held;
  std::map<std::uint64_t, int> run_of;
  auto one_run = [&](std::uint64_t id, int run_id) { return run_of.emplace(id, run_id).first->second == run_id; };
  for (const auto& [id, lease] : leases_) {
    if (lease.id != id) return "a lease filed under another evaluation's id";
    if (voided_.count(id) > 0) return "an evaluation both leased and voided";
    if (!one_run(id, lease.run_id)) return "the leases of one evaluation name two runs";
    ++held[lease.holder];
  }
  for (const auto& [holder, h] : holders_) {
    if (h.in_flight <= 0) return "a holder with nothing in flight is still listed";
    auto it = held.find(holder);
    if (it == held.end() || it->second != h.in_flight) return "a holder's in-flight count is not its leases";
  }
  if (held.size() != holders_.size()) return "a lease whose holder is not listed";
  for (const auto& [holder, ids] : cancels_) {
    for (std::uint64_t id : ids) {
      if (Held(id, holder) != nullptr) return "a worker owed a cancel of an evaluation it holds";
    }
  }
  for (const Wanted& w : wanted_) {
    if (!one_run(w.id, w.run_id)) return "a wanted entry names another run than its evaluation's";
  }
  for (const auto& [id, v] : voided_) {
    if (!one_run(id, v.run_id)) return "a voided entry names another run than its evaluation's";
  }
  for (const auto& [id, f] : former_) {
    if (f.worker_ids.empty()) return "a former-holder entry with no worker";
  }
  return "";
}

}  // namespace chainlab
