// The scheduler's parts, for the files that define them (not a public interface: master/scheduler.h
// is). One class, one poll loop (scheduler.cc: the loop, its timers and records), and its work split
// by concern: scheduler_messages.cc (set-up, the socket, hello), scheduler_results.cc (results,
// verification, cutting workers off), scheduler_dispatch.cc (what goes to which worker).
//
// Where every lease lives: in `book_` (master/lease_book.h), and nowhere else. An evaluation given
// to a worker is a lease there (Dispatch, DispatchConfirmations) until its answer comes
// (HandleResult: AnswerReceived), its result is refused (Refuse: Release), it expires (ExpireLeases:
// Expire), its worker goes (DropWorker: WorkerGone) or a verdict voids it (HandleResult: Void, then
// SendCancels). A lease that ends unanswered leaves its holder a former holder for a while (a late
// answer is not a lie), and gives its evaluation back: a first answer to the run queue (GiveBack:
// RunQueue::Release), a confirmation to the book's wanted line. The book also holds what each worker
// has in flight, the evaluations voided lately and the cancels owed. The run pipelines (queue_) hold
// the answers and what is decided; the pool (pool_) who is connected.
#pragma once

#include <zmq.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <set>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "common/result_rules.h"
#include "common/clock.h"
#include "master/cpu_bound.h"
#include "master/identities.h"
#include "master/lease_book.h"
#include "master/progress.h"
#include "master/run_queue.h"
#include "master/scheduler.h"
#include "master/worker_pool.h"
#include "master/zap_handler.h"
#include "proto/evaluation_wire.h"
#include "proto/handshake_monitor.h"
#include "proto/repeat_limiter.h"
#include "proto/wire.h"
#include "proto/zmq_wait.h"

namespace chainlab::scheduling {

using Clock = std::chrono::steady_clock;
inline double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
inline Clock::duration FromSeconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// A master_progress row (for `chainlab dashboard`), the workers' counts and last-seen times: this
// often. The allow-list file is looked at this often too.
inline constexpr double kRecordSeconds = 5.0;
inline constexpr double kAllowListPollSeconds = 2.0;

inline std::string Hex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) {
    out += digits[c >> 4];
    out += digits[c & 15];
  }
  return out;
}

// An evaluation that no connected worker can confirm (see Scheduler::Waiting).
struct Wait {
  int run_id;
  double since_unix;  // wall clock, for people
  std::string what;   // e.g. "a worker other than a:1 and b:2 to decide between their answers"
};

// "10:42:03", local time, from Unix seconds.
inline std::string ClockTime(double unix_seconds) { return LocalTime(unix_seconds, "%H:%M:%S"); }

class Scheduler {
 public:
  Scheduler(const CampaignConfig& config, const CampaignFingerprints& fingerprints, Store& store,
            std::vector<RunState> runs, const MasterOptions& options)
      : config_(config),
        fingerprint_(fingerprints.model),
        numerics_(fingerprints.numerics),
        store_(store),
        options_(options),
        verify_(options.verify.value_or(config.scheduler.verify)),
        confirm_machines_(options.confirm_machines.value_or(config.scheduler.confirm_machines)),
        speculation_(options.speculation.value_or(config.scheduler.speculation)),
        queue_(config, verify_, std::move(runs)),
        socket_(context_, zmq::socket_type::router),
        book_(FromSeconds(options.lease_base_seconds), FromSeconds(kFormerHolderSeconds)) {
    for (int v = 0; v < config.variant_count(); ++v) {
      wire_rules_.push_back(RulesToWire(queue_.variant_config(v).rules));
      wire_models_.push_back(ModelToWire(queue_.variant_config(v).model));
      variant_fingerprints_.push_back(v < static_cast<int>(fingerprints.variants.size()) ? fingerprints.variants[v]
                                                                                          : fingerprints.model);
    }
  }

  Result<MasterSummary> Run(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& on_bound);

 private:
  // ---------------------------------------------------------------------------------------------
  // Set-up

  // The master's own addresses (a worker from one of them is of its machine) and, from the setting
  // and with `auto` from what the campaign recorded, whether a lone machine may confirm itself.
  Status SetUpMachines();

  // With scheduler.confirm_machines = auto: a hello from `peer`, another machine than the master's,
  // makes two machines confirm from now on, for the rest of the campaign (recorded).
  void NoteMachine(const wire::Hello& hello, const std::string& peer);

  // Workers cut off in an earlier session stay cut off (by worker id and by CURVE key).
  Status LoadCutOffWorkers();

  // With keys: the ZAP handler bound (before the ROUTER binds: libzmq lets every CURVE client in
  // while no handler is bound), the ROUTER a CURVE server in the ZAP domain, its handshake
  // failures monitored.
  Status SetUpCurve();

  // Handshakes that failed before ZAP: the ZAP handler logs its own refusals (kAuth).
  void LogHandshakeFailures();

  // The allow-list, re-read when it changes on disk: added keys get in, and connected workers whose
  // key left it are cut off (a listed key banned without restarting the master).
  void WatchAllowList(Clock::time_point now);

  // Cut-offs an operator lifted (`chainlab forgive`, cut_off_lifts; scheduler_lifts.cc). At start
  // only the newest lift's id is noted (LoadCutOffWorkers already leaves lifted workers out); then,
  // polled as the allow-list is, each new lift lets its worker id, and its key from its machine, in.
  Status LoadCutOffLifts();
  void WatchCutOffLifts();

  // ---------------------------------------------------------------------------------------------
  // Messages

  bool AllDone() const { return queue_.done() == queue_.size(); }
  std::int64_t TotalSteps() const;

  void SendTo(const RoutingId& routing_id, wire::Envelope& envelope);

  void Reject(const RoutingId& routing_id, wire::RejectCode code, const std::string& reason, bool fatal);

  void ReceiveAll();

  // `routing_id`: the connection; `key`: the CURVE key the ZAP handler let in (empty in plaintext);
  // `peer`: the address the connection came from, as the socket reports it ("" if it cannot say).
  void Handle(const RoutingId& routing_id, const wire::Envelope& envelope, const PublicKey& key,
              const std::string& peer);

  void HandleHello(const RoutingId& routing_id, const wire::Hello& hello, const PublicKey& key,
                   const std::string& peer);

  // Refuses a Hello for good (a fatal Reject with `code`), logs it once per worker and reason, and
  // records it in door_refusals: not a cut-off, nothing of the worker's is counted.
  void RefuseAtDoor(const RoutingId& routing_id, const wire::Hello& hello, wire::RejectCode code, DoorRefusal reason,
                    const std::string& message);
  // The log line (once per worker and reason) and the door_refusals record of a refused Hello.
  void NoteDoorRefusal(const wire::Hello& hello, DoorRefusal reason, const std::string& message);

  // A message of another protocol version: refused for good with a Reject the peer can read (in its
  // own version where that reads as ours), recorded at the door if it was a Hello, and forgotten.
  void RefuseProtocol(const RoutingId& routing_id, const DecodedEnvelope& decoded, const void* data, std::size_t size);

  // ---------------------------------------------------------------------------------------------
  // Leases (the book's transitions are master/lease_book.h's)

  // Leases that ended unanswered (the book has put confirmations back in its wanted line): each
  // first answer goes back to its run (RunQueue::Release), to be dispatched again.
  void GiveBack(const std::vector<LeaseBook::Lease>& ended);

  // Returns the worker's leases to the queue and forgets it.
  void DropWorker(const RoutingId& routing_id, const std::string& why);

  // Stops a culprit for good (docs/verification.md), connected or gone (the one cut-off path): its key
  // denied on its machine, and each of its connections (its worker id, or with a key every connection
  // of that key from that machine) told so, its leases requeued, dropped; its answers not yet applied
  // forgotten, its id and key refused from then on, the reason recorded. `culprit`: who answered, with
  // which key, from which machine (an Answer's worker, key and machine; its result is not used).
  void CutOff(const Answer& culprit, const std::string& reason);
  // The same for the connected worker `routing_id` (nothing if it is not connected).
  void CutOff(const RoutingId& routing_id, const std::string& reason);

  // ---------------------------------------------------------------------------------------------
  // Results

  // A result that broke a rule: refused, its evaluation (if `held`: leased to this worker) dispatched
  // again, and counted against the worker (perhaps cutting it off).
  void Refuse(const RoutingId& routing_id, bool held, const ResultViolation& violation, std::uint64_t id);

  void HandleResult(const RoutingId& routing_id, const wire::EvaluationResult& wire_result);

  // A result for an evaluation not leased to this worker (`standing`, as the book says): voided work
  // (counted as waste), a late answer of a former holder (ignored), or one it was never given
  // (refused: not_leased).
  void HandleUnleased(const RoutingId& routing_id, const wire::EvaluationResult& wire_result,
                      LeaseBook::Standing standing);

  // A verdict: the agreeing workers are counted confirmed (or self-confirmed); each disagreeing
  // one (outvoted, or contradicting itself) is recorded and cut off, and its answers forgotten.
  void Verified(int run_id, const RunPipeline::Verified& v);

  // An evaluation Decide set aside (kMaxAnswers answers, no decision): its run waits, the answers
  // are recorded (disagreements, "no agreement") and the machines named; the master goes on.
  void SetAside(int run_id, std::uint64_t id);

  // The answer a result of connected worker `worker` makes (who it is, its result, CPU bounded).
  Answer AnswerOf(const Worker& worker, const EvaluationResult& result, bool lone) const;

  // The counts of a worker by id: the connected one's, or a record of their own (it left).
  WorkerCounts& CountFor(const WorkerId& worker_id);
  // The connected worker with this worker id, or nullptr.
  Worker* ConnectedById(const WorkerId& worker_id);

  // Tells each worker the ids the book says it must cancel (evaluations voided: LeaseBook::Void).
  void SendCancels();

  // ---------------------------------------------------------------------------------------------
  // Dispatch

  // How many evaluations each run may have in flight now: the setting, or with "auto" the workers'
  // capacity (with their prefetch) shared among the runs not done.
  int SpeculationLimit(int room) const;

  // `speculative`: what the worker is told (a confirmation is not, whatever its slot says: it holds
  // its run up).
  void AddItem(wire::EvaluationRequest* request, int run_id, const RunPipeline::Slot& slot, bool speculative);

  Clock::time_point LeaseDeadline(const RunPipeline::Slot& slot) const;

  // The confirmations the book's wanted line asks for, each from a worker other than those that
  // answered (the most different one with room); one that no connected worker can give waits for one
  // that can (back in line).
  void DispatchConfirmations(int prefetch, std::map<RoutingId, wire::Envelope>& requests);

  void Dispatch();

  // An evaluation that no connected worker can confirm: recorded (once) with what it waits for.
  void NoteWait(int run_id, std::uint64_t id, const RunPipeline::Slot& slot);

  // What runs wait for and since when, for the progress line and master_progress.waiting: no worker
  // connected, or evaluations no connected worker can confirm; "" if nothing waits.
  std::string Waiting() const;

  // ---------------------------------------------------------------------------------------------
  // Time

  void SendHeartbeats(Clock::time_point now);

  // Drops the workers silent for worker_timeout_ms (DropWorker: their leases given back).
  void PurgeWorkers(Clock::time_point now);

  // Leases past their deadline end (LeaseBook::Expire, logged, given back); voided evaluations and
  // former holders past their time are forgotten (LeaseBook::ForgetOld).
  void ExpireLeases(Clock::time_point now);

  void FlushCounts(Worker& worker);

  // A master_progress row, and every worker's counts and last-seen time.
  void RecordProgress(Clock::time_point now);

  Status Commit();

  void PrintProgress(Clock::time_point now);

  // Fills a MasterMetrics snapshot from the loop's state and hands it to options_.metrics
  // (scheduler_metrics.cc: the one place that reads the scheduler for a monitoring stack).
  void PublishMetrics(Clock::time_point now);

  const CampaignConfig& config_;
  std::string fingerprint_;  // the model's
  std::string numerics_;     // the campaign's numerics fingerprint
  Store& store_;
  MasterOptions options_;
  const VerifyPolicy verify_;
  const int confirm_machines_;  // the setting: 1, 2 or kConfirmMachinesAuto
  const int speculation_;  // the setting: 1, K, or kSpeculationAuto
  RunQueue queue_;
  // Per variant: the rules, open choices and model fingerprint every item of its runs carries.
  std::vector<wire::EvaluationRules> wire_rules_;
  std::vector<wire::ModelParameters> wire_models_;
  std::vector<std::string> variant_fingerprints_;
  int limit_ = 1;                                                        // the speculation limit of the last dispatch
  zmq::context_t context_{1};
  zmq::socket_t socket_;
  std::unique_ptr<ZapHandler> zap_;            // with CURVE keys only; destroyed before socket_
  std::unique_ptr<HandshakeMonitor> monitor_;  // with CURVE keys only
  std::string allow_signature_;                // of --allow as last read
  std::int64_t lifts_seen_ = 0;                // the newest cut_off_lifts id acted on
  RepeatLimiter handshake_log_{kHandshakeReportInterval};
  RepeatLimiter invalid_log_{kHandshakeReportInterval};
  RepeatLimiter cut_off_log_{kHandshakeReportInterval};
  RepeatLimiter door_log_{kHandshakeReportInterval};
  WorkerPool pool_;
  // Every lease, what each worker has in flight, voided evaluations, former holders, cancels owed,
  // the confirmations wanted (see the top of this file).
  LeaseBook book_;
  std::map<WorkerId, WorkerCounts> departed_counts_;           // counts of workers gone
  std::map<std::uint64_t, Wait> waits_;                        // evaluation id -> what it waits for
  double no_workers_since_ = 0;                                // Unix seconds; when the pool last became empty
  std::int64_t applied_ = 0, speculative_applied_ = 0, speculative_wasted_ = 0;
  std::int64_t cut_off_ = 0, disagreements_ = 0;
  int lone_warned_ = 0;
  // Who may confirm (verification.h): keys name machines when the allow-list holds more than one
  // key; a lone machine confirms itself while confirm_machines is 1 in force.
  ConfirmRules confirm_rules_;
  std::set<std::string> own_addresses_;  // the master's interfaces' addresses (OwnAddresses)
  CpuBound cpu_bound_;
  std::int64_t confirmed_ = 0, self_confirmed_ = 0;  // results applied, in this session
  std::int64_t start_steps_ = 0;
  Clock::time_point start_, last_commit_, last_progress_, last_record_, last_allow_poll_;
  Clock::time_point last_metrics_;  // the last PublishMetrics (epoch: never)
};

}  // namespace chainlab::scheduling
