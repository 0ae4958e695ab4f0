// How the CTRNN (common/ctrnn.h) is integrated over one step: a rule of the campaign
// (rules.integrator), named here apart from the network so that the evaluation's contract
// (common/evaluation.h) need not include the network and Eigen.
#pragma once

#include <string_view>

#include "common/status.h"

namespace chainlab {

enum class Integrator { kRungeKutta4, kForwardEuler };
std::string_view IntegratorName(Integrator integrator);  // "rk4", "euler"
// "rk4" or "euler"; anything else is an error naming it.
Result<Integrator> ParseIntegrator(std::string_view name);

}  // namespace chainlab
