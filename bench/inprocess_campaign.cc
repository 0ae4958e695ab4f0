// The same campaign as `chainlab run`, evaluated in-process on N threads: no sockets, no database,
// no worker processes. bench/campaign_throughput.sh compares the two; since a campaign with a steps
// budget makes the same evaluations however it is run, the ratio of wall times is the ratio of
// throughputs. Like every chainlab process it first pins glibc's libm choice (common/numerics_pin.h):
// unpinned, a CPU with FMA would run other code than `chainlab run` does, and the two would not be
// the same computation.
//   build/bench/inprocess_campaign CONFIG THREADS   ->  prints "evaluations steps seconds"
#include <atomic>
#include <chrono>
#include <cstdio>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "campaign/campaign_config.h"
#include "campaign/hill_climber.h"
#include "common/numerics_pin.h"
#include "worker/evaluate.h"
#include "worker/ode_runtime.h"

int main(int argc, char** argv) {
  using namespace chainlab;
  if (Status pinned = PinNumerics(argv); !pinned.ok()) std::fprintf(stderr, "%s\n", pinned.message().c_str());
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s CONFIG THREADS\n", argv[0]);
    return 2;
  }
  auto config = LoadCampaignConfig(argv[1]);
  if (!config.ok()) {
    std::fprintf(stderr, "%s\n", config.status().message().c_str());
    return 2;
  }
  if (!InitOde().ok()) return 1;
  const CampaignConfig& c = config.value();
  std::vector<RunState> runs;
  for (int id = 0; id < c.total_runs(); ++id) runs.push_back(InitialRunState(c, id));

  // The master's discipline: one evaluation per run at a time, runs taken from a shared queue.
  std::deque<int> ready;
  for (int id = 0; id < c.total_runs(); ++id) ready.push_back(id);
  std::mutex mutex;
  std::atomic<long> evaluations{0}, steps{0};
  auto work = [&] {
    while (true) {
      int run_id;
      std::optional<PendingEvaluation> pending;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (ready.empty()) return;
        run_id = ready.front();
        ready.pop_front();
      }
      RunState& run = runs[run_id];  // owned by this thread until pushed back
      pending = NextEvaluation(c, run);
      if (!pending) continue;
      auto result = Evaluate(InputFor(c, run, *pending));
      if (!result.ok()) {
        std::fprintf(stderr, "%s\n", result.status().message().c_str());
        std::abort();
      }
      Apply(c, run, *pending, result.value());
      ++evaluations;
      steps += result.value().steps_simulated;
      std::lock_guard<std::mutex> lock(mutex);
      ready.push_back(run_id);
    }
  };
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int t = 0; t < std::atoi(argv[2]); ++t) threads.emplace_back(work);
  for (std::thread& t : threads) t.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%ld %ld %.3f\n", evaluations.load(), steps.load(), seconds);
  return 0;
}
