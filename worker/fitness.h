// The fitness and success rules of one evaluation, as pure functions of the sensor values of each
// step, so that they can be tested on synthetic sensor traces without a simulation. By default the
// rulings' (the original code's, FitnessForm::kPerStep):
//   step score: both tip touch sensors fire ? 1 + D_back : D_left * D_right
//   fitness:    the maximum step score over the evaluation
// or eqn 3 as the paper prints it (FitnessForm::kEqn3, a campaign variant's model.fitness_form):
//   fitness:    both tips touched at some step ? 1 + the maximum D_back over every step
//                                              : the maximum D_left * D_right
// and in either form
//   success:    at some single step both tips touch and D_back > 0.825
#pragma once

#include "common/evaluation.h"
#include "worker/sensors.h"

namespace chainlab {

// kSuccessBackDistance, kFitnessMin/Max and kSuccessFitness: common/evaluation.h (the master checks
// results against them).

inline bool BothTipsTouch(const SensorValues& s) { return s[kTouchLeft] > 0.5 && s[kTouchRight] > 0.5; }
inline double StepScore(const SensorValues& s) {
  return BothTipsTouch(s) ? 1.0 + s[kDistanceBack] : s[kDistanceLeft] * s[kDistanceRight];
}
inline bool StepSucceeds(const SensorValues& s) { return BothTipsTouch(s) && s[kDistanceBack] > kSuccessBackDistance; }

// Accumulates the rules over the steps of one evaluation.
class FitnessTracker {
 public:
  explicit FitnessTracker(FitnessForm form = FitnessForm::kPerStep) : form_(form) {}

  // Scores the sensors read at step `step` (0-based).
  void Observe(const SensorValues& s, int step) {
    const double score = StepScore(s);
    if (score > fitness_) fitness_ = score;
    if (first_success_step_ < 0 && StepSucceeds(s)) first_success_step_ = step;
    if (form_ == FitnessForm::kEqn3) {
      touched_ = touched_ || BothTipsTouch(s);
      if (s[kDistanceBack] > max_back_) max_back_ = s[kDistanceBack];
      const double product = s[kDistanceLeft] * s[kDistanceRight];
      if (product > max_product_) max_product_ = product;
    }
  }
  double fitness() const {
    if (form_ == FitnessForm::kPerStep) return fitness_;
    return touched_ ? 1.0 + max_back_ : max_product_;
  }
  bool success() const { return first_success_step_ >= 0; }
  int first_success_step() const { return first_success_step_; }  // -1 if none

 private:
  FitnessForm form_;
  double fitness_ = 0.0;  // the per-step form's
  int first_success_step_ = -1;
  bool touched_ = false;                     // eqn 3: both tips touched at some step
  double max_back_ = 0.0, max_product_ = 0.0;  // eqn 3: over every step
};

}  // namespace chainlab
