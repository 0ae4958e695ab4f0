// `chainlab model [--morphology M]`: every number of the robot model and the evaluation's
// constants as JSON, with the model fingerprint master and workers compare.

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "campaign/open_choices.h"
#include "cli/commands.h"
#include "cli/fail.h"
#include "worker/model_description.h"
#include "worker/robot_model.h"

namespace chainlab {

void AddModelCommand(CLI::App& app, int* exit_code) {
  auto morphology = std::make_shared<std::string>("quadruped");
  auto choices = std::make_shared<bool>(false);
  auto sets = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand("model", "Print the robot model of a morphology as JSON");
  cmd->add_option("--morphology", *morphology, "quadruped or hexapod")->capture_default_str();
  cmd->add_option("--set", *sets, "NAME=VALUE: an open choice of the model (model.*), repeatable");
  cmd->add_flag("--choices", *choices, "Print the table of the open choices a variant may set (Markdown)");
  cmd->callback([morphology, choices, sets, exit_code] {
    if (*choices) {
      std::cout << OpenChoicesTable();
      *exit_code = 0;
      return;
    }
    auto m = ParseMorphology(*morphology);
    if (!m.ok()) {
      *exit_code = Fail("model", m.status().message());
      return;
    }
    CampaignConfig chosen;
    for (const std::string& set : *sets) {
      if (Status s = ApplyModelSetting(chosen, set); !s.ok()) {
        *exit_code = Fail("model", s.message());
        return;
      }
    }
    nlohmann::json description = DescribeModel(BuildRobotModel(m.value(), chosen.model));
    description["constants"] = DescribeConstants(chosen.model);
    description["fingerprint"] = ModelFingerprint(chosen.model);
    std::cout << description.dump(2) << "\n";
    *exit_code = 0;
  });
}

}  // namespace chainlab
