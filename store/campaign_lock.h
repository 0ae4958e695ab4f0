// Who may write a campaign database: one master (`chainlab run` or `chainlab master`) or one
// `chainlab grow` at a time. Each holds an exclusive flock on "DB.writer.lock" (beside the database,
// created if missing and left there: an unlocked lock file is harmless) for as long as it writes; the
// file says the holder's pid. A second writer is refused with that pid instead of mixing its writes in.
// (A lock file of its own: a flock on the database file would be released by SQLite's own closing
// of descriptors, and SQLite's locks last one transaction, not a session. Not "DB.lock": that is the
// Slurm batch script's, held by the job's shell around its master, deploy/slurm/chainlab.sbatch.)
#pragma once

#include <memory>
#include <string>

#include "common/status.h"

namespace chainlab {

class CampaignLock {
 public:
  ~CampaignLock();
  CampaignLock(const CampaignLock&) = delete;
  CampaignLock& operator=(const CampaignLock&) = delete;

  // Takes the lock of `db_path`, or fails at once, naming the database and the holder's pid (a
  // master still running, or a grow), or why the lock file cannot be opened.
  static Result<std::unique_ptr<CampaignLock>> Acquire(const std::string& db_path);

 private:
  explicit CampaignLock(int fd) : fd_(fd) {}
  int fd_;
};

}  // namespace chainlab
