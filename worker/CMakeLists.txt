# worker/: the simulation every worker runs: the robot model, its ODE world, sensors, motors,
# fitness, the scripted controllers and the evaluation function (chainlab_worker); the evaluator
# peer that serves a master over ZeroMQ (chainlab_net); and the `eval`, `model` and `worker`
# commands.
add_library(chainlab_worker STATIC
  evaluate.cc
  model_description.cc
  motors.cc
  ode_runtime.cc
  robot_model.cc
  robot_world.cc
  scripted.cc
)
target_link_libraries(chainlab_worker PUBLIC chainlab_common PkgConfig::ODE nlohmann_json::nlohmann_json)

add_library(chainlab_net STATIC evaluator_peer.cc wire_evaluation.cc)
target_link_libraries(chainlab_net PUBLIC chainlab_worker chainlab_proto chainlab_curve cppzmq spdlog::spdlog)

add_library(chainlab_worker_commands STATIC eval_command.cc model_command.cc worker_command.cc)
target_link_libraries(chainlab_worker_commands PUBLIC chainlab_net CLI11::CLI11 nlohmann_json::nlohmann_json)
