// `chainlab model`: print the robot model of a morphology (every part, joint, sensor and the
// target's placement) as JSON, so that docs and renderers read the numbers from the one place
// they are defined (worker/robot_model.cc) instead of copying them.
#pragma once

#include <CLI/CLI.hpp>

namespace chainlab {

// Adds the `model` subcommand to `app`; its callback sets *exit_code (0, or 2 on bad input).
void AddModelCommand(CLI::App& app, int* exit_code);

}  // namespace chainlab
