#include "master/cpu_bound.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace chainlab {

double CpuBound::Median() const {
  std::vector<double> sorted(recent_.begin(), recent_.end());
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  return sorted[sorted.size() / 2];
}

double CpuBound::low() const { return recent_.size() < kCpuLearnMin ? 0.0 : Median() / kCpuMargin; }

double CpuBound::high() const {
  return recent_.size() < kCpuLearnMin ? kMaxCpuPerStep : std::min(kMaxCpuPerStep, Median() * kCpuMargin);
}

double CpuBound::Clamp(double cpu_seconds, std::int64_t steps) const {
  const double n = static_cast<double>(std::max<std::int64_t>(steps, 1));
  if (!std::isfinite(cpu_seconds)) cpu_seconds = 0;
  return std::clamp(cpu_seconds, n * low(), n * high());
}

void CpuBound::Learn(double cpu_seconds, std::int64_t steps) {
  if (steps < 1 || !std::isfinite(cpu_seconds) || cpu_seconds <= 0) return;
  recent_.push_back(cpu_seconds / static_cast<double>(steps));
  if (recent_.size() > kCpuLearnWindow) recent_.pop_front();
}

}  // namespace chainlab
