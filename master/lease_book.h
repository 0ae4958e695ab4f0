// The lease book: every evaluation the scheduler handed to a worker and has not had answered (its
// leases), and what it must remember of leases that ended without an answer: the evaluations voided
// since (a result that comes anyway is wasted work), their former holders (a late answer is not a
// lie), the cancels owed to workers, and the evaluations that want a confirmation. A worker's
// in-flight count is the number of leases it holds here, nowhere else.
//
// "Confirmation", here and in the scheduler: one more answer of an evaluation, asked of a worker
// other than those that answered it (master/verification.h decides what counts as other); "first
// answer": the answer the run queue dispatches. Holders are named by their ZeroMQ routing id
// (`holder`) and, for former holders, by worker id (`holder_id`): a late answer comes on a new
// connection.
//
// Pure: no sockets, no store, no logging, no clock of its own (every time point is an argument). It
// says what happened (the leases that ended, the ids to cancel, where a result stands) and the
// scheduler acts on it (sends, logs, records, gives first answers back to the run queue).
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "master/identities.h"

namespace chainlab {

// How long a lost lease's former holder may still answer it without being taken for a liar.
inline constexpr double kFormerHolderSeconds = 600.0;

class LeaseBook {
 public:
  using Clock = std::chrono::steady_clock;

  // What a lease asks of its holder.
  enum class Kind { kFirst, kConfirmation };

  struct Lease {
    std::uint64_t id;  // the evaluation (EvaluationId)
    int run_id;
    RoutingId holder;            // routing id
    Clock::time_point deadline;  // after it the lease expires (Expire)
    Kind kind = Kind::kFirst;
    bool lone = false;  // a confirmation asked of the machine that answered already (no other connected)
  };

  // An evaluation that wants a confirmation.
  struct Wanted {
    int run_id;
    std::uint64_t id;
  };

  // Where a result for an evaluation stands (StandingOf).
  enum class Standing {
    kHeld,          // its sender holds a lease of it: the answer it was asked for
    kVoided,        // voided since it was dispatched (whoever sends it): wasted work of its run
    kFormerlyHeld,  // its sender held a lease of it that ended unanswered: a late answer
    kNeverGiven,    // none of the above: its sender was never given it
  };

  // `voided_memory`: how long a voided evaluation's late results count as wasted work;
  // `former_memory`: how long a former holder may still answer (kFormerHolderSeconds).
  LeaseBook(Clock::duration voided_memory, Clock::duration former_memory);

  // ---------------------------------------------------------------------------------------------
  // Transitions

  // Dispatch: evaluation `id` of run `run_id` is given to `holder` (worker id `holder_id`) until
  // `deadline`, for its first answer or a confirmation (`lone`: see Lease).
  // REQUIRES: `id` is not voided (a voided evaluation's id is never dispatched again: EvaluationId).
  void Dispatch(std::uint64_t id, int run_id, const RoutingId& holder, const WorkerId& holder_id,
                Clock::time_point deadline, Kind kind, bool lone = false);

  // Answer received: the lease of `id` held by `holder` ends with its answer. REQUIRES: held.
  void AnswerReceived(std::uint64_t id, const RoutingId& holder);

  // The lease of `id` held by `holder` ends unanswered (its result was refused): the holder becomes
  // a former holder of `id` until `now` + former memory, and a confirmation is wanted again, first
  // in line. Returns the lease: the caller gives a first answer back to its run (RunQueue::Release).
  // REQUIRES: held.
  Lease Release(std::uint64_t id, const RoutingId& holder, Clock::time_point now);

  // Expiry: every lease whose deadline is at or before `now` ends as Release ends one. Returns them,
  // in the book's order.
  std::vector<Lease> Expire(Clock::time_point now);

  // Worker gone: every lease `holder` holds ends as Release ends one, and the cancels owed to it are
  // dropped. Returns its leases, in the book's order.
  std::vector<Lease> WorkerGone(const RoutingId& holder, Clock::time_point now);

  // Void (a verdict made evaluation `id` of run `run_id` useless): every lease of it ends now, each
  // holder is owed a cancel of it (TakeCancels), and, if it was leased, a result that comes anyway
  // stands as voided until `now` + voided memory. Returns how many leases it ended.
  int Void(int run_id, std::uint64_t id, Clock::time_point now);

  // The ids each worker (routing id) must be told to cancel, owed since the last call; forgets them.
  std::map<RoutingId, std::vector<std::uint64_t>> TakeCancels();

  // Confirmation wanted: evaluation `id` of run `run_id` wants one more answer, last in line. An
  // entry whose evaluation is decided or voided meanwhile stays until its dispatcher skips it.
  void WantConfirmation(int run_id, std::uint64_t id);

  // Every evaluation that wants a confirmation, in line; the book's list is empty afterwards (the
  // dispatcher gives back, with WantConfirmation, those that still wait).
  std::deque<Wanted> TakeWanted();

  // Forgets the voided evaluations and the former holders whose time is up at `now`.
  void ForgetOld(Clock::time_point now);

  // The worker of routing id `holder` now calls itself `holder_id` (a repeated hello): it is a
  // former holder under that name from now on.
  void RenameHolder(const RoutingId& holder, const WorkerId& holder_id);

  // ---------------------------------------------------------------------------------------------
  // Queries

  // The lease of `id` held by `holder`, or nullptr; valid until the book's next transition.
  const Lease* Held(std::uint64_t id, const RoutingId& holder) const;

  // Where a result for `id` from `holder` (worker id `holder_id`) stands.
  Standing StandingOf(std::uint64_t id, const RoutingId& holder, const WorkerId& holder_id) const;

  // The run of voided evaluation `id`. REQUIRES: StandingOf(id, ...) is kVoided.
  int VoidedRun(std::uint64_t id) const { return voided_.at(id).run_id; }

  // How many leases `holder` holds (0 for one the book does not know).
  int InFlight(const RoutingId& holder) const;

  // The holders (routing ids) of `id`'s leases, in the book's order.
  std::vector<RoutingId> Holders(std::uint64_t id) const;

  // Whether a confirmation of `id` is leased (one more answer is on its way).
  bool ConfirmationLeased(std::uint64_t id) const;

  const std::deque<Wanted>& wanted() const { return wanted_; }
  std::size_t size() const { return leases_.size(); }  // leases held

  // "" if the book is consistent, else the first broken invariant, described (for tests):
  //   - each holder's in-flight count is the number of leases it holds, and is never 0;
  //   - no evaluation is both leased and voided, and no worker is owed a cancel of an id it holds;
  //   - an evaluation's leases, wanted entries and voided entry name one run;
  //   - every former-holder entry names a worker.
  std::string CheckInvariants() const;

 private:
  using LeaseMap = std::unordered_multimap<std::uint64_t, Lease>;  // evaluation id -> its leases

  struct Holder {
    WorkerId worker_id;
    int in_flight = 0;  // leases held (an entry goes when it reaches 0)
  };
  struct Voided {
    int run_id;
    Clock::time_point forget_at;
  };
  struct Former {
    std::vector<WorkerId> worker_ids;
    Clock::time_point forget_at;
  };

  LeaseMap::iterator Find(std::uint64_t id, const RoutingId& holder);
  // Ends `lease` unanswered (Release's effects) and returns it.
  Lease Unlease(LeaseMap::iterator lease, Clock::time_point now);
  // Ends `lease` without a trace (an answer, or a void): the holder's count goes down.
  void Erase(LeaseMap::iterator lease);

  const Clock::duration voided_memory_, former_memory_;
  LeaseMap leases_;
  std::map<RoutingId, Holder> holders_;                        // routing id -> who it is, what it holds
  std::deque<Wanted> wanted_;                                  // evaluations wanting a confirmation, in line
  std::unordered_map<std::uint64_t, Voided> voided_;           // voided evaluation id -> its run
  std::unordered_map<std::uint64_t, Former> former_;           // evaluation id -> workers that held it
  std::map<RoutingId, std::vector<std::uint64_t>> cancels_;    // routing id -> ids to cancel
};

}  // namespace chainlab
