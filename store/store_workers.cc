// The store's part for workers (store.h): their records, counts, rejections by rule, cut-offs and
// disagreements, written in the commit's transaction; and the reads of `chainlab status` and of a
// restarted master (who was cut off).
#include <algorithm>

#include "store/store.h"

namespace chainlab {

void Store::RecordWorker(const WorkerRecord& worker) { workers_.push_back(worker); }

const char* Store::UnconfirmedRunsSet() {
  return "unconfirmed_runs = (SELECT group_concat(run_id, ',') FROM (SELECT run_id FROM unconfirmed_results u "
         "WHERE u.worker_id = workers.worker_id ORDER BY run_id))";
}

void Store::RecordWorkerCounts(std::string_view worker_id, const WorkerCounts& counts) {
  conduct_.push_back({std::string(worker_id), counts});
}

void Store::RecordCutOff(std::string_view worker_id, std::string_view reason) {
  cut_offs_.push_back({std::string(worker_id), std::string(reason)});
}

void Store::RecordDisagreement(const DisagreementRecord& disagreement) { disagreements_.push_back(disagreement); }

void Store::RecordDoorRefusal(const DoorRefusalRecord& refusal) { refusals_.push_back(refusal); }

std::string_view DoorRefusalName(DoorRefusal reason) {
  switch (reason) {
    case DoorRefusal::kNumerics: return "numerics";
    case DoorRefusal::kModel: return "model";
    case DoorRefusal::kProtocol: return "protocol";
    case DoorRefusal::kNullEvaluator: return "null_evaluator";
    case DoorRefusal::kBadHello: return "bad_hello";
  }
  return "numerics";
}

Status Store::WriteWorkerRows(double now) {
  Status status;
  auto check = [&status](Status s) {
    if (status.ok() && !s.ok()) status = s;
  };
  Statement workers =
      db_.Prepare(InsertSql("workers", {"worker_id", "host", "pid", "capacity", "null_evaluator", "first_seen",
                                        "last_seen", "worker_group", "public_key", "numerics_fingerprint", "cpu",
                                        "peer_address"}) +
                  " ON CONFLICT(worker_id) DO UPDATE SET host = excluded.host, pid = excluded.pid, "
                  "capacity = excluded.capacity, last_seen = excluded.last_seen, worker_group = excluded.worker_group, "
                  "public_key = excluded.public_key, numerics_fingerprint = excluded.numerics_fingerprint, "
                  "cpu = excluded.cpu, peer_address = excluded.peer_address");
  for (const WorkerRecord& w : workers_) {
    workers.Bind(":worker_id", w.worker_id)
        .Bind(":host", w.host)
        .Bind(":pid", w.pid)
        .Bind(":capacity", w.capacity)
        .Bind(":null_evaluator", w.null_evaluator ? 1 : 0)
        .Bind(":first_seen", now)
        .Bind(":last_seen", now)
        .Bind(":worker_group", w.group)
        .Bind(":numerics_fingerprint", w.numerics_fingerprint)
        .Bind(":cpu", w.cpu)
        .Bind(":peer_address", w.peer_address);
    if (w.public_key.empty()) workers.BindNull(":public_key");
    else workers.Bind(":public_key", w.public_key);
    check(workers.Run());
  }
  Statement counts = db_.Prepare(
      "UPDATE workers SET evaluations = evaluations + :accepted, results_rejected = results_rejected + :rejected, "
      "results_verified = results_verified + :verified, results_self_confirmed = results_self_confirmed + "
      ":self_confirmed, disagreements = disagreements + :disagreements, last_seen = :now WHERE worker_id = "
      ":worker_id");
  Statement unconfirmed = db_.Prepare(
      InsertSql("unconfirmed_results", {"worker_id", "run_id", "results", "first_ordinal", "last_ordinal"}) +
      " ON CONFLICT(worker_id, run_id) DO UPDATE SET results = results + excluded.results, "
      "first_ordinal = min(first_ordinal, excluded.first_ordinal), "
      "last_ordinal = max(last_ordinal, excluded.last_ordinal)");
  Statement unconfirmed_total = db_.Prepare(
      "UPDATE workers SET results_unconfirmed = results_unconfirmed + :results, " + std::string(UnconfirmedRunsSet()) +
      " WHERE worker_id = :worker_id");
  Statement by_rule = db_.Prepare(
      InsertSql("worker_rejections", {"worker_id", "rule", "count", "last_at"}) +
      " ON CONFLICT(worker_id, rule) DO UPDATE SET count = count + excluded.count, last_at = excluded.last_at");
  for (const auto& [id, c] : conduct_) {
    std::int64_t rejected = 0;
    for (int rule = 0; rule < kResultRuleCount; ++rule) {
      const std::int64_t n = c.rejected[static_cast<std::size_t>(rule)];
      if (n == 0) continue;
      rejected += n;
      by_rule.Bind(":worker_id", id)
          .Bind(":rule", ResultRuleName(static_cast<ResultRule>(rule)))
          .Bind(":count", n)
          .Bind(":last_at", now);
      check(by_rule.Run());
    }
    counts.Bind(":accepted", c.accepted)
        .Bind(":rejected", rejected)
        .Bind(":verified", c.verified)
        .Bind(":self_confirmed", c.self_confirmed)
        .Bind(":disagreements", c.disagreements)
        .Bind(":now", now)
        .Bind(":worker_id", id);
    check(counts.Run());
    if (c.unconfirmed.empty()) continue;
    std::int64_t results = 0;
    for (const auto& [run_id, u] : c.unconfirmed) {
      unconfirmed.Bind(":worker_id", id)
          .Bind(":run_id", run_id)
          .Bind(":results", u.results)
          .Bind(":first_ordinal", u.first_ordinal)
          .Bind(":last_ordinal", u.last_ordinal);
      check(unconfirmed.Run());
      results += u.results;
    }
    unconfirmed_total.Bind(":results", results).Bind(":worker_id", id);
    check(unconfirmed_total.Run());
  }
  Statement cut = db_.Prepare(
      "UPDATE workers SET status = 'cut_off', cut_off_reason = :reason, cut_off_at = :now WHERE worker_id = "
      ":worker_id");
  for (const auto& [id, reason] : cut_offs_) {
    cut.Bind(":reason", reason).Bind(":now", now).Bind(":worker_id", id);
    check(cut.Run());
  }
  Statement disagreements = db_.Prepare(
      InsertSql("disagreements", {"at", "run_id", "ordinal", "worker_id", "fitness", "success", "first_success_step",
                                  "steps_simulated", "agreed_fitness", "agreed_by", "outcome"}));
  for (const DisagreementRecord& d : disagreements_) {
    disagreements.Bind(":at", now)
        .Bind(":run_id", d.run_id)
        .Bind(":ordinal", d.ordinal)
        .Bind(":worker_id", d.worker_id)
        .Bind(":fitness", d.answer.fitness)
        .Bind(":success", d.answer.success ? 1 : 0)
        .Bind(":first_success_step", d.answer.first_success_step)
        .Bind(":steps_simulated", d.answer.steps_simulated)
        .Bind(":agreed_by", d.agreed_by)
        .Bind(":outcome", !d.outcome.empty() ? d.outcome : d.agreed ? "outvoted" : "no agreement");
    if (d.agreed) disagreements.Bind(":agreed_fitness", d.agreed->fitness);
    else disagreements.BindNull(":agreed_fitness");
    check(disagreements.Run());
  }
  Statement refusals = db_.Prepare(
      InsertSql("door_refusals", {"worker_id", "reason", "host", "cpu", "detail", "count", "first_at", "last_at"}) +
      " ON CONFLICT(worker_id, reason) DO UPDATE SET host = excluded.host, cpu = excluded.cpu, "
      "detail = excluded.detail, count = count + excluded.count, last_at = excluded.last_at");
  for (const DoorRefusalRecord& r : refusals_) {
    refusals.Bind(":worker_id", r.worker_id)
        .Bind(":reason", DoorRefusalName(r.reason))
        .Bind(":host", r.host)
        .Bind(":cpu", r.cpu)
        .Bind(":detail", r.detail)
        .Bind(":count", r.count)
        .Bind(":first_at", now)
        .Bind(":last_at", now);
    check(refusals.Run());
  }
  return status;
}

namespace {

// A workers row of a cut-off worker (what WorkerTotals selects: peer_address "" before schema 4,
// unconfirmed_runs "" before schema 5).
CutOffWorker CutOffWorkerFrom(const Statement& q) {
  return {q.Text("worker_id"), q.Text("public_key"), q.Text("cut_off_reason"), q.Text("peer_address"),
          q.Text("unconfirmed_runs")};
}

// The door_refusals columns DoorRefusalFrom reads.
constexpr const char* kDoorRefusalColumns = "worker_id, reason, host, cpu, detail, count, last_at";

DoorRefusalRecord DoorRefusalFrom(const Statement& q) {
  DoorRefusalRecord r;
  r.worker_id = q.Text("worker_id");
  const std::string reason = q.Text("reason");
  for (DoorRefusal known : {DoorRefusal::kNumerics, DoorRefusal::kModel, DoorRefusal::kProtocol,
                            DoorRefusal::kNullEvaluator, DoorRefusal::kBadHello}) {
    if (reason == DoorRefusalName(known)) r.reason = known;
  }
  r.host = q.Text("host");
  r.cpu = q.Text("cpu");
  r.detail = q.Text("detail");
  r.count = q.Int("count");
  r.last_at = q.Real("last_at");
  return r;
}

}  // namespace

Result<WorkerSummary> Store::WorkerTotals() {
  WorkerSummary summary;
  if (schema_version_ < 3) return summary;
  const bool five = schema_version_ >= 5;
  Statement totals = db_.Prepare(
      "SELECT count(*) AS seen, total(evaluations) AS accepted, total(results_rejected) AS rejected, "
      "total(results_verified) AS verified, total(disagreements) AS disagreements, " +
      std::string(five ? "total(results_self_confirmed) AS self_confirmed, total(results_unconfirmed) AS unconfirmed"
                       : "0 AS self_confirmed, 0 AS unconfirmed") +
      ", count(public_key) AS keyed FROM workers");
  if (!totals.ok()) return totals.error();
  if (!totals.Step()) return totals.error();
  summary.seen = totals.Int("seen");
  summary.accepted = static_cast<std::int64_t>(totals.Real("accepted"));
  summary.rejected = static_cast<std::int64_t>(totals.Real("rejected"));
  summary.verified = static_cast<std::int64_t>(totals.Real("verified"));
  summary.disagreements = static_cast<std::int64_t>(totals.Real("disagreements"));
  summary.self_confirmed = static_cast<std::int64_t>(totals.Real("self_confirmed"));
  summary.unconfirmed = static_cast<std::int64_t>(totals.Real("unconfirmed"));
  summary.keyed = totals.Int("keyed");
  if (!totals.error().ok()) return totals.error();
  Statement cut = db_.Prepare(
      "SELECT worker_id, coalesce(public_key, '') AS public_key, coalesce(cut_off_reason, '') AS cut_off_reason, " +
      std::string(schema_version_ >= 4 ? "coalesce(peer_address, '')" : "''") + " AS peer_address, " +
      std::string(five ? "coalesce(unconfirmed_runs, '')" : "''") +
      " AS unconfirmed_runs FROM workers WHERE status = 'cut_off' ORDER BY cut_off_at, worker_id");
  if (!cut.ok()) return cut.error();
  while (cut.Step()) summary.cut_off.push_back(CutOffWorkerFrom(cut));
  if (!cut.error().ok()) return cut.error();
  Statement aside = db_.Prepare(
      "SELECT run_id, ordinal, group_concat(worker_id || ' (fitness ' || printf('%.17g', fitness) || ')', ', ') "
      "AS answers FROM disagreements WHERE outcome = 'no agreement' GROUP BY run_id, ordinal ORDER BY run_id, "
      "ordinal");
  if (!aside.ok()) return aside.error();
  while (aside.Step()) {
    summary.set_aside.push_back("run " + std::to_string(aside.Int("run_id")) + ", evaluation " +
                                std::to_string(aside.Int("ordinal")) + ": " + aside.Text("answers"));
  }
  if (!aside.error().ok()) return aside.error();
  return summary;
}

Result<std::vector<DoorRefusalRecord>> Store::DoorRefusals() {
  std::vector<DoorRefusalRecord> out;
  if (schema_version_ < 4) return out;
  Statement q = db_.Prepare("SELECT " + std::string(kDoorRefusalColumns) +
                            " FROM door_refusals ORDER BY last_at DESC, worker_id");
  if (!q.ok()) return q.error();
  while (q.Step()) out.push_back(DoorRefusalFrom(q));
  if (!q.error().ok()) return q.error();
  return out;
}

Result<std::optional<Store::LastProgress>> Store::LatestProgress() {
  if (schema_version_ < 4) return std::optional<LastProgress>();
  Statement q =
      db_.Prepare("SELECT at, coalesce(waiting, '') AS waiting FROM master_progress ORDER BY at DESC LIMIT 1");
  if (!q.ok()) return q.error();
  if (!q.Step()) {
    if (!q.error().ok()) return q.error();
    return std::optional<LastProgress>();
  }
  LastProgress last{q.Real("at"), q.Text("waiting")};
  if (!q.error().ok()) return q.error();
  return std::optional<LastProgress>(std::move(last));
}

}  // namespace chainlab
