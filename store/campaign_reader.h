// The dashboard's read side: every SQL statement of `chainlab dashboard`, over its own read-only
// connection to a campaign database that a master may be writing right now (WAL: readers never
// block the master's commits, nor it them). Each call is one short read transaction, so what it
// returns is one state the campaign passed through. Nothing here ever writes.
//
// Thread-safe: calls are serialised on one connection (each takes milliseconds).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "campaign/campaign_config.h"
#include "common/status.h"
#include "dashboard/fig4.h"
#include "store/sqlite_util.h"

namespace chainlab {

// Workers whose last-seen time is this recent count as connected (the master refreshes it every 5 s).
inline constexpr double kWorkerRecentSeconds = 30.0;
// The window of the campaign's evaluation rate.
inline constexpr double kRateWindowSeconds = 60.0;
// A master that wrote no progress row for this long is taken as not running.
inline constexpr double kMasterIdleSeconds = 20.0;

class CampaignReader {
 public:
  // Opens `path` read-only after the checks `chainlab status` and `chainlab report` make: a missing
  // file, a file that is not SQLite, a database of another application, a newer schema or a
  // database without a campaign is an error naming the file and the problem.
  static Result<std::unique_ptr<CampaignReader>> Open(const std::string& path);

  const CampaignConfig& config() const { return config_; }

  // PRAGMA data_version: changes whenever another connection (the master) has committed.
  Result<std::int64_t> DataVersion();

  // The campaign: name, seed, config, runs active/done, evaluations, the evaluation rate over the
  // last minute, the workers seen (host, slots, last seen), budget spent and ETA. `now`: Unix time.
  Result<nlohmann::json> Campaign(double now);
  // Every run's current state, in run order.
  Result<nlohmann::json> Runs();
  // One run: its state, the parent's fitness after every adoption and re-evaluation (Fig. 3a), its
  // scaffold events and successes. nullopt for a run the campaign does not have.
  Result<std::optional<nlohmann::json>> Run(int run_id);
  // What Fig. 4 is computed from (dashboard/fig4.h).
  Result<Fig4Input> Fig4Data();
  // The generation of a run's success `seq` (success) or lineage entry `ordinal` (when it succeeded,
  // or was adopted): what a replay re-evaluates; nullopt if there is none.
  Result<std::optional<std::int64_t>> GenerationOf(int run_id, bool success, std::int64_t number);

 private:
  CampaignReader(Database db, CampaignConfig config, int schema_version)
      : db_(std::move(db)), config_(std::move(config)), schema_version_(schema_version) {}
  // Runs `body` inside one read transaction, serialised with the other calls.
  template <typename T, typename Body>
  Result<T> InRead(Body&& body);

  std::mutex mutex_;
  Database db_;
  CampaignConfig config_;
  int schema_version_ = 0;
};

}  // namespace chainlab
