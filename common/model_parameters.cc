#include "common/model_parameters.h"

#include <string>

namespace chainlab {

std::string_view FitnessFormName(FitnessForm form) { return form == FitnessForm::kEqn3 ? "eqn3" : "per_step"; }

Result<FitnessForm> ParseFitnessForm(std::string_view name) {
  for (FitnessForm form : {FitnessForm::kPerStep, FitnessForm::kEqn3}) {
    if (name == FitnessFormName(form)) return form;
  }
  return Status::InvalidArgument("must be \"per_step\" or \"eqn3\", not \"" + std::string(name) + "\"");
}

}  // namespace chainlab
