#include "common/ctrnn.h"

#include <string>

namespace chainlab {
namespace {

Eigen::VectorXd Sigmoid(const Eigen::VectorXd& x) { return (1.0 + (-x.array()).exp()).inverse().matrix(); }

}  // namespace

Ctrnn::Ctrnn(const Genome& genome, Integrator integrator) : integrator_(integrator) {
  const int n = genome.shape().neurons;
  const int s = genome.shape().sensors;
  inverse_tau_.resize(n);
  theta_.resize(n);
  weights_.resize(n, n);
  sensor_weights_.resize(n, s);
  for (int i = 0; i < n; ++i) {
    inverse_tau_(i) = 1.0 / genome.tau(i);
    theta_(i) = genome.theta(i);
    for (int j = 0; j < n; ++j) weights_(i, j) = genome.w(j, i);
    for (int k = 0; k < s; ++k) sensor_weights_(i, k) = genome.n(k, i);
  }
  y_ = Eigen::VectorXd::Zero(n);
  drive_ = Eigen::VectorXd::Zero(n);
}

Eigen::VectorXd Ctrnn::Derivative(const Eigen::VectorXd& y) const {
  return (inverse_tau_.array() * (-y + weights_ * Sigmoid(y - theta_) + drive_).array()).matrix();
}

void Ctrnn::Step(const Eigen::VectorXd& sensors, double h) {
  drive_ = sensor_weights_ * sensors;
  if (integrator_ == Integrator::kForwardEuler) {
    y_ += h * Derivative(y_);
    return;
  }
  const Eigen::VectorXd k1 = Derivative(y_);
  const Eigen::VectorXd k2 = Derivative(y_ + (h / 2) * k1);
  const Eigen::VectorXd k3 = Derivative(y_ + (h / 2) * k2);
  const Eigen::VectorXd k4 = Derivative(y_ + h * k3);
  y_ += (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
}

Eigen::VectorXd Ctrnn::Outputs() const { return Sigmoid(y_ - theta_); }

}  // namespace chainlab
