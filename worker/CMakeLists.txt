# worker/: the simulation every worker runs: the robot model, its ODE world, sensors, motors,
# fitness, the scripted controllers and the evaluation function; and the `eval` command.
add_library(chainlab_worker STATIC
  evaluate.cc
  motors.cc
  ode_runtime.cc
  robot_model.cc
  robot_world.cc
  model_description.cc
  scripted.cc
)
target_link_libraries(chainlab_worker PUBLIC chainlab_common PkgConfig::ODE nlohmann_json::nlohmann_json)

add_library(chainlab_worker_commands STATIC eval_command.cc model_command.cc)
target_link_libraries(chainlab_worker_commands PUBLIC chainlab_worker CLI11::CLI11 nlohmann_json::nlohmann_json)
