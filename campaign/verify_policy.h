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

// The campaign setting `scheduler.confirm_machines` (docs/verification.md): how many machines must
// give a result that would change a lineage before it is applied (no effect with verify "none").
//   1     a lone machine may confirm itself (self-confirmed: it catches a flaky process)
//   2     two machines, whatever one machine's number of processes, keys or names
//   auto  1 while every worker the campaign has seen came from the master's own machine, 2 from
//         the first worker that connects from another address on, for the rest of the campaign
inline constexpr int kConfirmMachinesAuto = 0;
std::string ConfirmMachinesName(int confirm_machines);  // "1", "2", "auto"
// "1", "2" or "auto"; an error naming the text otherwise.
Result<int> ParseConfirmMachines(std::string_view text);

}  // namespace chainlab
