// The fitness and success rules of one evaluation (the rulings, as the original code computes
// them), as pure functions of the sensor values of each step, so that they can be tested on
// synthetic sensor traces without a simulation.
//   step score: both tip touch sensors fire ? 1 + D_back : D_left * D_right
//   fitness:    the maximum step score over the evaluation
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
  // Scores the sensors read at step `step` (0-based).
  void Observe(const SensorValues& s, int step) {
    const double score = StepScore(s);
    if (score > fitness_) fitness_ = score;
    if (first_success_step_ < 0 && StepSucceeds(s)) first_success_step_ = step;
  }
  double fitness() const { return fitness_; }
  bool success() const { return first_success_step_ >= 0; }
  int first_success_step() const { return first_success_step_; }  // -1 if none

 private:
  double fitness_ = 0.0;
  int first_success_step_ = -1;
};

}  // namespace chainlab
