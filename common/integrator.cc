#include "common/integrator.h"

#include <string>

namespace chainlab {

std::string_view IntegratorName(Integrator integrator) {
  return integrator == Integrator::kRungeKutta4 ? "rk4" : "euler";
}

Result<Integrator> ParseIntegrator(std::string_view name) {
  if (name == "rk4") return Integrator::kRungeKutta4;
  if (name == "euler") return Integrator::kForwardEuler;
  return Status::InvalidArgument("unknown integrator '" + std::string(name) + "' (expected rk4 or euler)");
}

}  // namespace chainlab
