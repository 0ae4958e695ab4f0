// What a result's CPU seconds may count (docs/verification.md, "CPU time"). A worker measures its
// own CPU time, and nothing can check a measurement; but an evaluation's CPU time follows from its
// steps within a wide margin, so a claim is bounded by the steps simulated (which verification
// checks): at most kMaxCpuPerStep seconds per step until the master has learned the per-step time
// from confirmed results (by two machines, or by a lone machine itself), then within a factor kCpuMargin of their median either way.
// A worker claiming absurd CPU seconds then cannot end (or prolong) a CPU-budget run by more than
// that margin. No clocks, no I/O.
#pragma once

#include <cstdint>
#include <deque>

namespace chainlab {

// Seconds per simulated step a result may claim before anything is learned: 22 times a quadruped
// step on this project's fast machines (~90 µs), 5 times the slowest measured (380 µs), and above a
// hexapod step on either (135 µs and about 4 times that).
inline constexpr double kMaxCpuPerStep = 0.002;
// The factor either side of the learned per-step time a claim may be off by.
inline constexpr double kCpuMargin = 10.0;
// The confirmed results the median is taken over (the latest), and how many it needs.
inline constexpr std::size_t kCpuLearnWindow = 256;
inline constexpr std::size_t kCpuLearnMin = 16;

class CpuBound {
 public:
  // `cpu_seconds` claimed for a result of `steps` simulated steps, clamped to the bounds (above).
  double Clamp(double cpu_seconds, std::int64_t steps) const;
  // Learns from a confirmed result: the CPU seconds it counts and its steps (results of fewer than 1
  // step teach nothing).
  void Learn(double cpu_seconds, std::int64_t steps);
  // The per-step bounds now: [low, high] seconds.
  double low() const;
  double high() const;

 private:
  double Median() const;  // of recent_; REQUIRES recent_.size() >= kCpuLearnMin
  std::deque<double> recent_;  // seconds per step of the latest confirmed results
};

}  // namespace chainlab
