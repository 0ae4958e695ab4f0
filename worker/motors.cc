#include "worker/motors.h"

namespace chainlab {

MotorMap::MotorMap(const RobotModel& model, NeuronLayout layout)
    : model_(model), neurons_(NeuronCount(model.morphology, layout)) {
  const int leg_neurons = LegCount(model.morphology) * kMotorsPerLeg;
  const int claw_base = leg_neurons, arms = leg_neurons + 1;
  const int tips = layout == NeuronLayout::kStandard ? leg_neurons + 2 : leg_neurons + 1;
  int leg_joint = 0;
  for (const JointSpec& joint : model.joints) {
    switch (joint.kind) {
      case JointKind::kHip:
      case JointKind::kKnee: neuron_of_joint_.push_back(leg_joint++); break;
      case JointKind::kClawBase: neuron_of_joint_.push_back(claw_base); break;
      case JointKind::kClawArm: neuron_of_joint_.push_back(arms); break;
      case JointKind::kClawTip: neuron_of_joint_.push_back(tips); break;
    }
  }
}

void MotorMap::DesiredAngles(std::span<const double> outputs, std::span<double> desired) const {
  for (std::size_t j = 0; j < neuron_of_joint_.size(); ++j) {
    const JointSpec& joint = model_.joints[j];
    const double o = outputs[neuron_of_joint_[j]];
    desired[j] = world_constants::kTargetMargin * (joint.lo + o * (joint.hi - joint.lo));
  }
}

}  // namespace chainlab
