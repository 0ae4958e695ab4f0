# master/: the campaign side: config, hill climbers and scaffold, the scheduler (one poll loop), the
# SQLite store; and the `chainlab` executable that assembles every subcommand.
file(READ presets/demo.toml DEMO_PRESET)
file(READ presets/paper.toml PAPER_PRESET)
configure_file(presets.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/master/presets.h @ONLY)
# Editing a preset re-runs the configuration that embeds it.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS presets/demo.toml presets/paper.toml)

add_library(chainlab_master STATIC
  campaign.cc
  campaign_config.cc
  hill_climber.cc
  replay.cc
  scheduler.cc
  sqlite_util.cc
  store.cc
  summary.cc
  zap_handler.cc
)
target_include_directories(chainlab_master PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(chainlab_master PUBLIC chainlab_worker chainlab_net chainlab_curve SQLite::SQLite3 tomlplusplus::tomlplusplus
                      spdlog::spdlog cppzmq)

add_library(chainlab_master_commands STATIC analysis_commands.cc analysis_scripts.cc campaign_commands.cc keygen_command.cc)
target_link_libraries(chainlab_master_commands PUBLIC chainlab_master CLI11::CLI11 nlohmann_json::nlohmann_json)
# Where `chainlab report` finds analysis/*.py when it runs from the build tree (installed, it uses
# PREFIX/share/chainlab/analysis, below).
target_compile_definitions(chainlab_master_commands PRIVATE
                           CHAINLAB_SOURCE_ANALYSIS_DIR="${PROJECT_SOURCE_DIR}/analysis")

add_executable(chainlab chainlab.cc)
target_link_libraries(chainlab PRIVATE chainlab_master_commands chainlab_worker_commands)
install(TARGETS chainlab RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/analysis/ DESTINATION share/chainlab/analysis
        USE_SOURCE_PERMISSIONS FILES_MATCHING PATTERN "*.py" PATTERN "test_*" EXCLUDE PATTERN "__pycache__" EXCLUDE)
