# worker/: the simulation (chainlab_sim: the robot model, its ODE world, sensors, motors, fitness,
# the scripted controllers, the evaluation function, the model and numerics fingerprints) and the worker
# processes that serve a master with it over ZeroMQ (chainlab_worker: the evaluator peer, the null
# evaluator, the supervisor).
add_library(chainlab_sim STATIC
  evaluate.cc
  model_description.cc
  motors.cc
  numerics_fingerprint.cc
  ode_runtime.cc
  robot_model.cc
  robot_world.cc
  scripted.cc
  scripted_fig1.cc
  step_speed.cc
  trace_measures.cc
)
target_link_libraries(chainlab_sim PUBLIC chainlab_common PkgConfig::ODE nlohmann_json::nlohmann_json)

add_library(chainlab_worker STATIC evaluator_peer.cc null_evaluator.cc supervisor.cc)
target_link_libraries(chainlab_worker PUBLIC chainlab_sim chainlab_proto chainlab_curve cppzmq spdlog::spdlog)
