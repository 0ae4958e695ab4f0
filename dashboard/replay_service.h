// Replays for the dashboard: each re-evaluates one recorded controller as `chainlab replay` does, in
// a child process (`chainlab replay --db F --run R --success S|--generation G --trace T.csv --json`,
// common/subprocess.h), so that a slow or stuck simulation never holds the server: at most
// `parallel` children at a time, the rest queued (at most `max_queued`), each stopped after
// `timeout`. Finished replays (the replay's JSON with the trace as JSON, dashboard/
// trace_json.h) are kept in a bounded cache, the least recently asked for dropped first.
//
// Request() never blocks on a simulation: it answers at once with the replay's state.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

namespace chainlab {

struct ReplayServiceOptions {
  std::string chainlab;     // the chainlab executable that runs `replay`
  std::string db;           // the campaign database
  std::string scratch_dir;  // where the children's trace and output files go (removed after each)
  int parallel = 2;
  int max_queued = 16;
  int cache_entries = 16;
  std::chrono::milliseconds timeout = std::chrono::seconds(120);
};

// One replay: a run's success seq, or a lineage entry (by the generation it was adopted at), under
// one layout of the campaign (CampaignLayout::version: a growth renumbers the runs, so that run id
// R after it is another run than before).
struct ReplayKey {
  int run_id = 0;
  bool success = false;
  std::int64_t number = 0;      // the success seq, or the lineage ordinal
  std::int64_t generation = 0;  // lineage entries: the generation `chainlab replay --generation` gets
  std::int64_t layout = 0;      // the CampaignLayout version the run id belongs to
  auto operator<=>(const ReplayKey& other) const {
    return std::tie(layout, run_id, success, number) <=>
           std::tie(other.layout, other.run_id, other.success, other.number);
  }
  bool operator==(const ReplayKey& other) const { return (*this <=> other) == 0; }
};

struct ReplayState {
  enum class Phase { kQueued, kRunning, kDone, kFailed, kBusy };
  Phase phase = Phase::kQueued;
  int position = 0;                              // kQueued: replays ahead of it
  std::shared_ptr<const nlohmann::json> result;  // kDone
  std::string error;                             // kFailed, kBusy
};

class ReplayService {
 public:
  explicit ReplayService(ReplayServiceOptions options);
  // Stops the running children (bounded) and the threads.
  ~ReplayService();
  ReplayService(const ReplayService&) = delete;
  ReplayService& operator=(const ReplayService&) = delete;

  // The state of replay `key`, queueing it if it is neither cached, queued nor running (kBusy if the
  // queue is full). A failed replay is reported once, then forgotten (asking again retries it; the
  // last 64 failures not asked for again are kept).
  ReplayState Request(const ReplayKey& key);

 private:
  void WorkerLoop();
  // Runs one replay to its end; the JSON, or an error message.
  std::shared_ptr<const nlohmann::json> RunReplay(const ReplayKey& key, std::string* error);
  void Cache(const ReplayKey& key, std::shared_ptr<const nlohmann::json> result);

  const ReplayServiceOptions options_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::deque<ReplayKey> queue_;
  std::vector<ReplayKey> running_;
  std::map<ReplayKey, std::string> failed_;
  std::list<std::pair<ReplayKey, std::shared_ptr<const nlohmann::json>>> cache_;  // most recent first
  std::vector<std::thread> threads_;
  std::uint64_t counter_ = 0;  // names the scratch files
};

}  // namespace chainlab
