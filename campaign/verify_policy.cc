#include "campaign/verify_policy.h"

#include <string>

namespace chainlab {

std::string_view VerifyPolicyName(VerifyPolicy policy) {
  switch (policy) {
    case VerifyPolicy::kNone: return "none";
    case VerifyPolicy::kAdopted: return "adopted";
    case VerifyPolicy::kAll: return "all";
  }
  return "?";
}

Result<VerifyPolicy> ParseVerifyPolicy(std::string_view name) {
  for (VerifyPolicy p : {VerifyPolicy::kNone, VerifyPolicy::kAdopted, VerifyPolicy::kAll}) {
    if (name == VerifyPolicyName(p)) return p;
  }
  return Status::InvalidArgument("unknown verify policy '" + std::string(name) + "' (expected none, adopted or all)");
}

}  // namespace chainlab
