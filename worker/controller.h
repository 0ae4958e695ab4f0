// What drives the robot: a source of motor-neuron outputs, one set per step. The evolved CTRNN is
// one; the scripted lift and walk (scripted.h) are others. The simulation treats them alike.
#pragma once

#include <span>

#include <Eigen/Dense>

#include "common/ctrnn.h"
#include "worker/sensors.h"

namespace chainlab {

class Controller {
 public:
  virtual ~Controller() = default;
  // Called once per step, after the sensors are read: fills `outputs` (one per motor neuron, each
  // in [0, 1]) for step `step` (0-based), time step dt.
  virtual void Act(int step, const SensorValues& sensors, double dt, std::span<double> outputs) = 0;
};

// The evolved controller: the CTRNN of a genome, updated once per step.
class CtrnnController : public Controller {
 public:
  CtrnnController(const Genome& genome, Integrator integrator) : network_(genome, integrator) {}
  void Act(int, const SensorValues& sensors, double dt, std::span<double> outputs) override {
    network_.Step(Eigen::Map<const Eigen::VectorXd>(sensors.data(), sensors.size()), dt);
    const Eigen::VectorXd o = network_.Outputs();
    for (int i = 0; i < o.size(); ++i) outputs[i] = o(i);
  }

 private:
  Ctrnn network_;
};

}  // namespace chainlab
