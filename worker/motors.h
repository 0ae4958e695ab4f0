// From motor-neuron outputs to desired joint angles (the rulings' "Motors and the controller").
// Each joint listens to one neuron: leg joints to their own, the claw base to its own, both claw
// arms to one shared neuron and both claw tips to another (standard layout), or arms and tips to a
// single grip neuron (compact layout). A neuron output o in (0, 1) becomes the desired angle
// 0.95 * (lo + o * (hi - lo)) of the joint's range.
#pragma once

#include <span>
#include <vector>

#include "common/morphology.h"
#include "worker/robot_model.h"

namespace chainlab {

class MotorMap {
 public:
  MotorMap(const RobotModel& model, NeuronLayout layout);

  int neurons() const { return neurons_; }
  int joints() const { return static_cast<int>(neuron_of_joint_.size()); }
  int NeuronOf(int joint) const { return neuron_of_joint_[joint]; }
  // Fills desired (one per joint) from outputs (one per neuron). REQUIRES: sizes match.
  void DesiredAngles(std::span<const double> outputs, std::span<double> desired) const;

 private:
  const RobotModel& model_;
  int neurons_;
  std::vector<int> neuron_of_joint_;
};

}  // namespace chainlab
