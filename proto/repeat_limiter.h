// Keeps a log readable when the same event repeats: a peer that is refused at its handshake
// reconnects every 100 ms (libzmq's ZMQ_RECONNECT_IVL), and each attempt is the same news. The
// first occurrence of a key is reported at once; repeats of it are counted and reported at most
// once per interval, with their number.
#pragma once

#include <chrono>
#include <map>
#include <string>

namespace chainlab {

// How often a repeating handshake failure or refusal is reported (the master's ZAP refusals and
// failed handshakes): a refused peer retries every 100 ms, so 30 s turns some 300 lines into one,
// while a new problem still shows at once and a lasting one at least twice a minute.
inline constexpr std::chrono::seconds kHandshakeReportInterval{30};

class RepeatLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  explicit RepeatLimiter(Clock::duration interval) : interval_(interval) {}

  // Records one occurrence of `key`. Returns 0 if it should not be reported now; otherwise the
  // number of occurrences it stands for (1 the first time, then 1 + the repeats not reported).
  int Occurred(const std::string& key, Clock::time_point now = Clock::now()) {
    if (entries_.size() >= kMaxKeys && !entries_.count(key)) entries_.clear();  // bounded memory
    auto [it, first] = entries_.try_emplace(key);
    Entry& entry = it->second;
    ++entry.unreported;
    if (!first && now - entry.last_reported < interval_) return 0;
    entry.last_reported = now;
    const int count = entry.unreported;
    entry.unreported = 0;
    return count;
  }

 private:
  static constexpr std::size_t kMaxKeys = 4096;  // distinct keys remembered (peers x reasons)
  struct Entry {
    Clock::time_point last_reported{};
    int unreported = 0;
  };
  Clock::duration interval_;
  std::map<std::string, Entry> entries_;
};

}  // namespace chainlab
