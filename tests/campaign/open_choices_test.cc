// Tests of campaign/open_choices.h: the registry of what a variant may set, its refusals by name,
// and docs/model.md's table of it (the table must be the registry's, so that the docs never list a
// choice the code does not have, or miss one it has).
#include "campaign/open_choices.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

namespace chainlab {
namespace {

TEST(OpenChoices, EveryChoiceHasOneNameAUnitARangeAWhyAndReadsBackWhatItSets) {
  std::set<std::string> names;
  const CampaignConfig defaults;
  for (const OpenChoice& c : OpenChoices()) {
    EXPECT_TRUE(names.insert(std::string(c.name)).second) << c.name << " twice";
    EXPECT_FALSE(c.range.empty()) << c.name;
    EXPECT_FALSE(c.why.empty()) << c.name;
    EXPECT_FALSE(RefusedChoice(c.name).has_value()) << c.name << " is both open and refused";
    // Setting a choice to its default changes nothing, and the value reads back.
    CampaignConfig config;
    ASSERT_TRUE(c.set(config, c.get(defaults)).ok()) << c.name;
    EXPECT_EQ(FormatCampaignConfig(config), FormatCampaignConfig(defaults)) << c.name;
    EXPECT_EQ(config.model, defaults.model) << c.name;
  }
  for (const char* required : {"model.back_sensor_x", "model.claw_base_x", "model.claw_base_z",
                               "model.arm_open_degrees", "model.claw_friction", "model.claw_rolling_friction",
                               "model.ground_friction", "model.servo_gain", "model.strong_max_force",
                               "model.claw_max_force", "model.still_window_steps", "model.fitness_form",
                               "rules.integrator", "rules.touch", "rules.bias_range", "rules.expected_replacements",
                               "scaffold.initial_steps", "scaffold.harden_distance", "scaffold.ease_steps",
                               "scaffold.failure_generations"}) {
    EXPECT_NE(FindOpenChoice(required), nullptr) << required << " is not an open choice";
  }
}

TEST(OpenChoices, WhatChangesTheGenomeOrTable1OrTheStepIsRefusedByName) {
  for (const char* refused : {"rules.layout", "model.time_step", "model.target_mass", "model.target_size",
                              "model.leg_length", "campaign.seed", "budget.per_run", "scheduler.verify"}) {
    EXPECT_TRUE(RefusedChoice(refused).has_value()) << refused;
    CampaignConfig config;
    const Status s = ApplyChoice(config, refused, ChoiceValue(1.0));
    ASSERT_FALSE(s.ok()) << refused;
    EXPECT_NE(s.message().find(refused), std::string::npos) << s.message();
  }
}

TEST(OpenChoices, ValuesAreCheckedAndAWrongOneChangesNothing) {
  CampaignConfig config;
  EXPECT_FALSE(ApplyChoice(config, "model.servo_gain", ChoiceValue(0.0)).ok());
  EXPECT_FALSE(ApplyChoice(config, "model.servo_gain", ChoiceValue(std::string("fast"))).ok());
  EXPECT_FALSE(ApplyChoice(config, "model.still_window_steps", ChoiceValue(2.5)).ok());
  EXPECT_EQ(config.model, ModelParameters{});
  ASSERT_TRUE(ApplyChoice(config, "model.servo_gain", ChoiceValue(std::int64_t{8})).ok()) << "an integer is a number";
  EXPECT_EQ(config.model.servo_gain, 8.0);
  ASSERT_TRUE(ApplyChoice(config, "rules.bias_range", ChoiceValue(4.0)).ok());
  EXPECT_EQ(config.rules.ranges.bias.hi, 4.0);
}

TEST(ChoiceValue, TextReadsBackAsTheSameValue) {
  for (const ChoiceValue& v : {ChoiceValue(0.9), ChoiceValue(1e-4), ChoiceValue(45.0), ChoiceValue(std::int64_t{50}),
                               ChoiceValue(std::string("eqn3")), ChoiceValue(true)}) {
    auto back = ParseChoiceValue(ChoiceValueText(v));
    ASSERT_TRUE(back.ok()) << ChoiceValueText(v);
    EXPECT_EQ(back.value(), v) << ChoiceValueText(v);
  }
  EXPECT_EQ(ChoiceValueText(ChoiceValue(0.9)), "0.9");
  EXPECT_EQ(ChoiceValueText(ChoiceValue(45.0)), "45.0");
  EXPECT_EQ(ParseChoiceValue("eqn3").value(), ChoiceValue(std::string("eqn3"))) << "a bare word is a name";
  EXPECT_FALSE(ParseChoiceValue("1.2.3").ok());
}

// Checks that the Markdown file `path` holds the registry's table between the markers.
void ExpectTheRegistrysTable(const std::string& path) {
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::string begin = "<!-- open choices: `chainlab model --choices` writes this table -->\n";
  const std::string end = "<!-- end of the open choices -->";
  const std::size_t from = doc.find(begin), to = doc.find(end);
  ASSERT_NE(from, std::string::npos) << path << " lacks the marker " << begin;
  ASSERT_NE(to, std::string::npos) << path << " lacks the marker " << end;
  EXPECT_EQ(doc.substr(from + begin.size(), to - from - begin.size()), OpenChoicesTable())
      << path << "'s table of the open choices is not the registry's: paste `chainlab model --choices`";
}

TEST(OpenChoices, DocsModelMdAndConfigMdHoldTheRegistrysTable) {
  ExpectTheRegistrysTable(CHAINLAB_MODEL_DOC);
  ExpectTheRegistrysTable(CHAINLAB_CONFIG_DOC);
}

}  // namespace
}  // namespace chainlab
