#include "master/worker_conduct.h"

namespace chainlab {

std::optional<std::string> WorkerConduct::Invalid(const ResultViolation& violation, double now) {
  ++by_rule_[static_cast<std::size_t>(violation.rule)];
  ++in_a_row_;
  recent_.push_back(now);
  while (!recent_.empty() && now - recent_.front() > kInvalidWindowSeconds) recent_.pop_front();
  std::string why;
  if (in_a_row_ >= kMaxInvalidInARow) {
    why = std::to_string(in_a_row_) + " invalid results in a row";
  } else if (static_cast<int>(recent_.size()) >= kMaxInvalidPerWindow) {
    why = std::to_string(recent_.size()) + " invalid results within " +
          std::to_string(static_cast<int>(kInvalidWindowSeconds)) + " s";
  } else {
    return std::nullopt;
  }
  return why + " (" + Summary() + "), the last: " + violation.detail;
}

std::string WorkerConduct::Summary() const {
  std::string out;
  for (int i = 0; i < kResultRuleCount; ++i) {
    if (by_rule_[static_cast<std::size_t>(i)] == 0) continue;
    out += (out.empty() ? "" : ", ") + std::string(ResultRuleName(static_cast<ResultRule>(i))) + ": " +
           std::to_string(by_rule_[static_cast<std::size_t>(i)]);
  }
  return out;
}

}  // namespace chainlab
