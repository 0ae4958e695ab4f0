// `chainlab model [--morphology M]`: every number of the robot model and the evaluation's
// constants as JSON, with the model fingerprint master and workers compare.

#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/fail.h"
#include "worker/model_description.h"
#include "worker/robot_model.h"

namespace chainlab {

void AddModelCommand(CLI::App& app, int* exit_code) {
  auto morphology = std::make_shared<std::string>("quadruped");
  CLI::App* cmd = app.add_subcommand("model", "Print the robot model of a morphology as JSON");
  cmd->add_option("--morphology", *morphology, "quadruped or hexapod")->capture_default_str();
  cmd->callback([morphology, exit_code] {
    auto m = ParseMorphology(*morphology);
    if (!m.ok()) {
      *exit_code = Fail("model", m.status().message());
      return;
    }
    nlohmann::json description = DescribeModel(RobotModelFor(m.value()));
    description["constants"] = DescribeConstants();
    description["fingerprint"] = ModelFingerprint();
    std::cout << description.dump(2) << "\n";
    *exit_code = 0;
  });
}

}  // namespace chainlab
