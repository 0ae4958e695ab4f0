// Scripted controllers, kept in the product to show that the world is solvable:
//   lift: grips the target at d = 0 and swings it onto the robot's back, so that Success() holds;
//   walk: an open-loop gait that moves the main body forward (at least 1 m in 4000 steps).
// Both write motor-neuron outputs, so they drive the robot through the same motors as a CTRNN.
#pragma once

#include <memory>
#include <string_view>

#include "common/morphology.h"
#include "common/status.h"
#include "worker/controller.h"

namespace chainlab {

enum class ScriptedBehaviour { kLift, kWalk };
Result<ScriptedBehaviour> ParseScriptedBehaviour(std::string_view name);  // "lift", "walk"
std::string_view ScriptedBehaviourName(ScriptedBehaviour behaviour);
// The number of steps that shows the behaviour: the lift's whole swing, the walk's 20 s.
int DefaultScriptedSteps(ScriptedBehaviour behaviour);

std::unique_ptr<Controller> MakeScriptedController(ScriptedBehaviour behaviour, Morphology morphology,
                                                   NeuronLayout layout);

// The plateau analysis's "forced lift" (analysis/plateau.py, docs/results.md): `inner` drives the
// robot until the first step at which both claw tips touch the target; from that step on the legs
// hold the outputs `inner` gave them then, the pincers close fully and the claw base swings to the
// top of its range, as the scripted lift does. It asks whether a grip the evolved controller reached
// could be lifted past the back sensor's threshold at all. `inner` must outlive it.
std::unique_ptr<Controller> MakeLiftOnceGripped(Controller& inner, Morphology morphology, NeuronLayout layout);

}  // namespace chainlab
