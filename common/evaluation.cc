#include "common/evaluation.h"

namespace chainlab {

std::string_view TouchRuleName(TouchRule rule) { return rule == TouchRule::kTargetOnly ? "target" : "any"; }

Result<TouchRule> ParseTouchRule(std::string_view name) {
  if (name == "target") return TouchRule::kTargetOnly;
  if (name == "any") return TouchRule::kAnyObject;
  return Status::InvalidArgument("unknown touch rule '" + std::string(name) + "' (expected target or any)");
}

}  // namespace chainlab
