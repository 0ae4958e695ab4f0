// The campaign setting `scheduler.verify` (docs/verification.md): which results a second worker
// must confirm before they are applied.
#pragma once

#include <string_view>

#include "common/status.h"

namespace chainlab {

enum class VerifyPolicy {
  kNone,     // results are applied as they come (after the result rules)
  kAdopted,  // everything that reaches the lineage: the initial parent, re-evaluations, and every
             // child that would be adopted or claims a success (the default)
  kAll,      // every result
};
std::string_view VerifyPolicyName(VerifyPolicy policy);  // "none", "adopted", "all"
Result<VerifyPolicy> ParseVerifyPolicy(std::string_view name);

}  // namespace chainlab
