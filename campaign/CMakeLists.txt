# campaign/: the campaign model: its config (TOML files and the presets in presets/), the hill
# climber with its run state and transitions (the paper's Fig. 2), the verify policy. No database,
# no network, no simulator: plain values in, plain values out (reading a config file is the only I/O).
file(READ presets/demo.toml DEMO_PRESET)
file(READ presets/paper.toml PAPER_PRESET)
file(READ presets/trials.toml TRIALS_PRESET)
file(READ presets/variants.toml VARIANTS_PRESET)
configure_file(presets.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/campaign/presets.h @ONLY)
# Editing a preset re-runs the configuration that embeds it.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS presets/demo.toml presets/paper.toml
             presets/trials.toml presets/variants.toml)

add_library(chainlab_campaign STATIC
  campaign_config.cc
  campaign_cost.cc
  growth.cc
  hill_climber.cc
  open_choices.cc
  verify_policy.cc
)
target_include_directories(chainlab_campaign PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(chainlab_campaign PUBLIC chainlab_common tomlplusplus::tomlplusplus)

chainlab_forbid_simulator(chainlab_campaign)
chainlab_forbid_network(chainlab_campaign)
