// The store's part for lifted cut-offs (store.h): `chainlab forgive` records them, a running or
// restarted master and `chainlab status` read them (docs/verification.md, "Lifting a cut-off").
#include "common/clock.h"
#include "store/store.h"

namespace chainlab {

Status Store::RecordCutOffLifts(const std::vector<CutOffLift>& lifts) {
  if (schema_version_ < 6) {
    return Status::FailedPrecondition("database '" + path() + "' has schema version " +
                                      std::to_string(schema_version_) + ", before cut_off_lifts (schema 6)");
  }
  if (Status s = db_.Exec("BEGIN IMMEDIATE"); !s.ok()) return s;
  Statement insert = db_.Prepare(InsertSql("cut_off_lifts", {"at", "worker_id", "public_key", "machine", "note"}));
  Statement lift = db_.Prepare("UPDATE workers SET status = 'lifted' WHERE worker_id = :worker_id AND status = 'cut_off'");
  const std::string now = IsoUtcNow();
  Status s;
  for (const CutOffLift& l : lifts) {
    insert.Bind(":at", now).Bind(":worker_id", l.worker_id).Bind(":machine", l.machine).Bind(":note", l.note);
    if (l.public_key.empty()) insert.BindNull(":public_key");
    else insert.Bind(":public_key", l.public_key);
    if (s.ok()) s = insert.Run();
    lift.Bind(":worker_id", l.worker_id);
    if (s.ok()) s = lift.Run();
  }
  if (s.ok()) s = db_.Exec("COMMIT");
  if (!s.ok()) db_.Exec("ROLLBACK");
  return s;
}

Result<std::vector<CutOffLift>> Store::CutOffLifts(std::int64_t after_id) {
  std::vector<CutOffLift> out;
  if (schema_version_ < 6) return out;
  Statement q = db_.Prepare(
      "SELECT id, at, coalesce(worker_id, ''), coalesce(public_key, ''), coalesce(machine, ''), note "
      "FROM cut_off_lifts WHERE id > :after ORDER BY id");
  if (!q.ok()) return q.error();
  q.Bind(":after", after_id);
  while (q.Step()) out.push_back({q.Int(0), q.Text(1), q.Text(2), q.Text(3), q.Text(4), q.Text(5)});
  if (!q.error().ok()) return q.error();
  return out;
}

}  // namespace chainlab
