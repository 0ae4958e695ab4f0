# common/: what master and worker share: genome, mutation, CTRNN, random generator, errors.
add_library(chainlab_common STATIC
  ctrnn.cc
  genome.cc
  morphology.cc
  mutation.cc
  rng.cc
  stop_signal.cc
)
target_include_directories(chainlab_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(chainlab_common PUBLIC Eigen3::Eigen)
