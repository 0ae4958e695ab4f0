// The continuous-time recurrent neural network of the paper, as the original code integrates it:
//   tau_i dy_i/dt = -y_i + sum_j w_ji sigma(y_j - theta_j) + sum_k n_ki s_k
//   output o_i = sigma(y_i - theta_i),  sigma(x) = 1 / (1 + e^-x),  y(0) = 0,
// the sensors s held constant over one step of size h. RK4 by default; forward Euler selectable.
#pragma once

#include <Eigen/Dense>

#include "common/genome.h"
#include "common/integrator.h"
#include "common/status.h"

namespace chainlab {

class Ctrnn {
 public:
  // Builds the network of a genome. REQUIRES: the genome is valid (ValidateGenome), so tau > 0.
  Ctrnn(const Genome& genome, Integrator integrator);

  // Advances the state by one step of size h with sensor values s (size: genome sensors).
  void Step(const Eigen::VectorXd& sensors, double h);
  // The outputs sigma(y_i - theta_i), each in [0, 1] (in double precision sigma rounds to exactly
  // 1 for inputs above ~36.7, and to 0 below ~-745).
  Eigen::VectorXd Outputs() const;
  const Eigen::VectorXd& state() const { return y_; }
  int neurons() const { return static_cast<int>(y_.size()); }

 private:
  // dy/dt at state y with the current step's sensor drive.
  Eigen::VectorXd Derivative(const Eigen::VectorXd& y) const;

  Integrator integrator_;
  Eigen::VectorXd inverse_tau_;  // 1 / tau_i
  Eigen::MatrixXd weights_;      // weights_(i, j) = w_ji: row i collects the inputs of neuron i
  Eigen::VectorXd theta_;
  Eigen::MatrixXd sensor_weights_;  // (i, k) = n_ki
  Eigen::VectorXd y_;
  Eigen::VectorXd drive_;  // sum_k n_ki s_k for the step in progress
};

}  // namespace chainlab
