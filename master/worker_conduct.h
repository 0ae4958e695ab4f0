// When a worker is cut off (docs/verification.md): its results broke the result rules
// (common/result_rules.h) kMaxInvalidInARow times in a row, or kMaxInvalidPerWindow times within
// kInvalidWindowSeconds; or it disagreed with the agreed answer of a verified evaluation
// (master/verification.h). An honest worker never breaks a rule, so the thresholds only bound how
// much a broken one can cost before it is stopped (each invalid result is requeued); they are not a
// tolerance for honest noise.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "common/result_rules.h"

namespace chainlab {

inline constexpr int kMaxInvalidInARow = 3;
inline constexpr int kMaxInvalidPerWindow = 10;
inline constexpr double kInvalidWindowSeconds = 60.0;

class WorkerConduct {
 public:
  // A result that kept the rules: ends a run of invalid ones.
  void Valid() { in_a_row_ = 0; }
  // A result that broke `violation.rule` at `now` (seconds, any monotonic origin). Returns the
  // reason to cut the worker off if this one crosses a threshold, e.g. "3 invalid results in a row
  // (first_success_step: 3), the last: first_success_step 150 with 100 steps simulated".
  std::optional<std::string> Invalid(const ResultViolation& violation, double now);

 private:
  std::string Summary() const;  // the rules broken so far, with counts

  int in_a_row_ = 0;
  std::deque<double> recent_;  // times of the invalid results within the window
  std::array<std::int64_t, kResultRuleCount> by_rule_{};
};

}  // namespace chainlab
