# common/: what master and worker share: the evaluation contract (evaluation.h), genome, mutation,
# CTRNN, the random generator and the run's seeds, errors, and process plumbing (logging, host facts,
# child processes, the stop signal, the pinning of glibc's libm choice). No ODE, no ZeroMQ, no SQLite.
add_library(chainlab_common STATIC
  csv.cc
  file_owner.cc
  ctrnn.cc
  duration_text.cc
  evaluation.cc
  genome.cc
  host.cc
  integrator.cc
  logging.cc
  model_parameters.cc
  morphology.cc
  mutation.cc
  net_address.cc
  numerics_pin.cc
  read_file.cc
  result_rules.cc
  rng.cc
  run_seeds.cc
  self_executable.cc
  stop_signal.cc
  subprocess.cc
)
# The versions (chainlab's, from project(VERSION), and the protocol's), generated once.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/common/version.h @ONLY)
target_include_directories(chainlab_common PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(chainlab_common PUBLIC Eigen3::Eigen spdlog::spdlog)
