# cli/: the `chainlab` executable: main and one small file per subcommand, on top of the libraries,
# and the commands' text output (the summary table, in its own library so that its test links it).
# The only target that links both the master's library and the simulator (replay needs both).
add_library(chainlab_cli_text STATIC campaign_progress.cc status_checks.cc status_json.cc summary.cc)
target_link_libraries(chainlab_cli_text PUBLIC chainlab_store chainlab_dashboard nlohmann_json::nlohmann_json)

add_executable(chainlab
  analysis_scripts.cc
  backup_command.cc
  campaign_session.cc
  children_command.cc
  cost_command.cc
  create_command.cc
  curve_options.cc
  dashboard_command.cc
  eval_command.cc
  export_command.cc
  fail.cc
  forgive_command.cc
  grow_command.cc
  keygen_command.cc
  main.cc
  master_command.cc
  metrics_endpoint.cc
  model_command.cc
  replay_command.cc
  report_command.cc
  run_command.cc
  status_command.cc
  version_text.cc
  worker_command.cc
)
target_link_libraries(chainlab PRIVATE chainlab_cli_text chainlab_master chainlab_dashboard chainlab_worker CLI11::CLI11 nlohmann_json::nlohmann_json)
# Where `chainlab report` finds analysis/*.py when it runs from the build tree (installed, it uses
# PREFIX/share/chainlab/analysis, below).
target_compile_definitions(chainlab PRIVATE CHAINLAB_SOURCE_ANALYSIS_DIR="${PROJECT_SOURCE_DIR}/analysis"
                           CHAINLAB_SOURCE_STORE_DIR="${PROJECT_SOURCE_DIR}/store"
                           CHAINLAB_SOURCE_DASHBOARD_DIR="${PROJECT_SOURCE_DIR}/dashboard/web"
                           CHAINLAB_BUILD_TYPE="$<IF:$<BOOL:${CMAKE_BUILD_TYPE}>,${CMAKE_BUILD_TYPE},default>")
install(TARGETS chainlab RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/analysis/ DESTINATION share/chainlab/analysis
        USE_SOURCE_PERMISSIONS FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
