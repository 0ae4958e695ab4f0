#include "dashboard/replay_service.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/read_file.h"
#include "common/subprocess.h"
#include "dashboard/trace_json.h"

namespace chainlab {
namespace {

using namespace std::chrono_literals;

constexpr std::chrono::milliseconds kWaitSlice = 100ms;  // how often a running replay checks for shutdown
constexpr std::chrono::milliseconds kStopGrace = 3s;     // SIGTERM to SIGKILL for a child being stopped
constexpr std::size_t kMaxErrorText = 600;               // of a failed child's stderr, in the error
constexpr int kMaxFailedKept = 64;                       // failures not asked for again yet

// The child's output file `path`, or "" if there is none.
std::string ReadText(const std::string& path) {
  Result<std::string> text = ReadFileText(path);
  return text.ok() ? std::move(text).value() : std::string();
}

std::string Describe(const ReplayKey& k) {
  return "run " + std::to_string(k.run_id) + (k.success ? ", success " : ", lineage entry ") + std::to_string(k.number);
}

// The last line that is not empty (the child's "chainlab replay: error: ..."), shortened.
std::string LastLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  const std::size_t at = text.rfind('\n');
  if (at != std::string::npos) text = text.substr(at + 1);
  if (text.size() > kMaxErrorText) text = text.substr(0, kMaxErrorText) + "...";
  return text;
}

}  // namespace

ReplayService::ReplayService(ReplayServiceOptions options) : options_(std::move(options)) {
  for (int i = 0; i < std::max(1, options_.parallel); ++i) threads_.emplace_back([this] { WorkerLoop(); });
}

ReplayService::~ReplayService() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

ReplayState ReplayService::Request(const ReplayKey& key) {
  std::lock_guard<std::mutex> lock(mutex_);
  ReplayState state;
  for (auto it = cache_.begin(); it != cache_.end(); ++it) {
    if (it->first == key) {
      cache_.splice(cache_.begin(), cache_, it);  // most recently asked for
      state.phase = ReplayState::Phase::kDone;
      state.result = cache_.front().second;
      return state;
    }
  }
  if (auto failed = failed_.find(key); failed != failed_.end()) {
    state.phase = ReplayState::Phase::kFailed;
    state.error = failed->second;
    failed_.erase(failed);
    return state;
  }
  if (std::find(running_.begin(), running_.end(), key) != running_.end()) {
    state.phase = ReplayState::Phase::kRunning;
    return state;
  }
  auto queued = std::find(queue_.begin(), queue_.end(), key);
  if (queued != queue_.end()) {
    state.phase = ReplayState::Phase::kQueued;
    state.position = static_cast<int>(queued - queue_.begin());
    return state;
  }
  if (static_cast<int>(queue_.size()) >= options_.max_queued) {
    state.phase = ReplayState::Phase::kBusy;
    state.error = std::to_string(queue_.size()) + " replays are waiting already; ask again later";
    return state;
  }
  queue_.push_back(key);
  state.phase = ReplayState::Phase::kQueued;
  state.position = static_cast<int>(queue_.size()) - 1;
  wake_.notify_one();
  return state;
}

void ReplayService::WorkerLoop() {
  while (true) {
    ReplayKey key;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      key = queue_.front();
      queue_.pop_front();
      running_.push_back(key);
    }
    std::string error;
    std::shared_ptr<const nlohmann::json> result = RunReplay(key, &error);
    std::lock_guard<std::mutex> lock(mutex_);
    running_.erase(std::find(running_.begin(), running_.end(), key));
    if (result) {
      Cache(key, std::move(result));
    } else {
      failed_[key] = error;
      while (static_cast<int>(failed_.size()) > kMaxFailedKept) failed_.erase(failed_.begin());
    }
  }
}

void ReplayService::Cache(const ReplayKey& key, std::shared_ptr<const nlohmann::json> result) {
  cache_.emplace_front(key, std::move(result));
  while (static_cast<int>(cache_.size()) > std::max(1, options_.cache_entries)) cache_.pop_back();
}

std::shared_ptr<const nlohmann::json> ReplayService::RunReplay(const ReplayKey& key, std::string* error) {
  std::string base;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    base = options_.scratch_dir + "/replay-" + std::to_string(++counter_);
  }
  const std::string trace = base + ".csv", out = base + ".json", err = base + ".err";
  std::vector<std::string> argv{options_.chainlab, "replay", "--db", options_.db, "--run", std::to_string(key.run_id)};
  if (key.success) argv.insert(argv.end(), {"--success", std::to_string(key.number)});
  else argv.insert(argv.end(), {"--generation", std::to_string(key.generation)});
  argv.insert(argv.end(), {"--trace", trace, "--json"});
  auto cleanup = [&] {
    for (const std::string& f : {trace, out, err}) std::remove(f.c_str());
  };

  auto pid = SpawnProgramWithOutput(options_.chainlab, argv, out, err);
  if (!pid.ok()) {
    *error = pid.status().message();
    cleanup();
    return nullptr;
  }
  // Wait in slices, so that a shutdown or the time limit stops the child.
  const auto deadline = std::chrono::steady_clock::now() + options_.timeout;
  std::optional<int> code;
  while (!code) {
    auto waited = WaitChildFor(pid.value(), kWaitSlice);
    if (!waited.ok()) {
      *error = waited.status().message();
      cleanup();
      return nullptr;
    }
    code = waited.value();
    if (code) break;
    bool stopping;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping = stopping_;
    }
    if (stopping || std::chrono::steady_clock::now() >= deadline) {
      StopChild(pid.value(), kStopGrace);
      *error = stopping ? "the dashboard is shutting down"
                        : Describe(key) + ": the replay did not finish within " +
                              std::to_string(options_.timeout.count() / 1000) + " s and was stopped";
      cleanup();
      return nullptr;
    }
  }
  if (*code != 0) {
    *error = Describe(key) + ": chainlab replay failed (exit status " + std::to_string(*code) +
             "): " + LastLine(ReadText(err));
    cleanup();
    return nullptr;
  }
  nlohmann::json result = nlohmann::json::parse(ReadText(out), nullptr, false);
  if (result.is_discarded() || !result.is_object() || !result.contains("fitness")) {
    *error = Describe(key) + ": chainlab replay printed no result this dashboard understands";
    cleanup();
    return nullptr;
  }
  auto parsed = TraceCsvToJson(ReadText(trace), Describe(key) + " trace");
  cleanup();
  if (!parsed.ok()) {
    *error = parsed.status().message();
    return nullptr;
  }
  result.erase("trace");  // the scratch file's name
  result["kind"] = key.success ? "success" : "lineage";
  result["number"] = key.number;
  result["trace"] = std::move(parsed).value();
  return std::make_shared<const nlohmann::json>(std::move(result));
}

}  // namespace chainlab
