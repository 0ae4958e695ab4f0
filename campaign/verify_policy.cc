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

std::string ConfirmMachinesName(int confirm_machines) {
  return confirm_machines == kConfirmMachinesAuto ? "auto" : std::to_string(confirm_machines);
}

Result<int> ParseConfirmMachines(std::string_view text) {
  if (text == "auto") return kConfirmMachinesAuto;
  if (text == "1") return 1;
  if (text == "2") return 2;
  return Status::InvalidArgument("must be 1, 2 or auto, not '" + std::string(text) + "'");
}

}  // namespace chainlab
