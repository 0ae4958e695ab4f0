# master/: the campaign side: config, hill climbers and scaffold, the scheduler (one poll loop), the
# SQLite store. It shares only the evaluation contract with the worker (common/, proto/): it never
# simulates, so it neither includes worker/ nor links ODE (checked below and by
# tests/architecture_test.sh).
file(READ presets/demo.toml DEMO_PRESET)
file(READ presets/paper.toml PAPER_PRESET)
file(READ presets/trials.toml TRIALS_PRESET)
configure_file(presets.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/master/presets.h @ONLY)
# Editing a preset re-runs the configuration that embeds it.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS presets/demo.toml presets/paper.toml
             presets/trials.toml)

add_library(chainlab_master STATIC
  campaign.cc
  campaign_config.cc
  hill_climber.cc
  lineage_hash.cc
  progress.cc
  replay.cc
  run_pipeline.cc
  run_queue.cc
  scheduler.cc
  scheduler_dispatch.cc
  scheduler_messages.cc
  scheduler_results.cc
  schema.cc
  sqlite_util.cc
  store.cc
  store_queries.cc
  store_workers.cc
  summary.cc
  verification.cc
  worker_conduct.cc
  worker_pool.cc
  zap_handler.cc
)
target_include_directories(chainlab_master PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(chainlab_master PUBLIC chainlab_common chainlab_proto chainlab_curve SQLite::SQLite3
                      tomlplusplus::tomlplusplus spdlog::spdlog cppzmq)

# The master's library must not depend on the simulator: walk its link dependencies.
function(chainlab_collect_links target out)
  set(seen ${${out}})
  get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
  get_target_property(private ${target} LINK_LIBRARIES)
  foreach(dep IN LISTS links private)
    if(dep AND NOT dep IN_LIST seen)
      list(APPEND seen ${dep})
      if(TARGET ${dep})
        chainlab_collect_links(${dep} seen)
      endif()
    endif()
  endforeach()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()
# chainlab_forbid_simulator(TARGET): a configure error if TARGET links ODE or the simulator's libraries.
function(chainlab_forbid_simulator target)
  set(links "")
  chainlab_collect_links(${target} links)
  foreach(forbidden PkgConfig::ODE chainlab_sim chainlab_worker)
    if(forbidden IN_LIST links)
      message(FATAL_ERROR "${target} links ${forbidden}: the master's side must not depend on the simulator")
    endif()
  endforeach()
endfunction()
chainlab_forbid_simulator(chainlab_master)

add_subdirectory(dashboard)
