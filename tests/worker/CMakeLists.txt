# tests/worker: one test file per module of worker/.
chainlab_test(fitness_test SOURCES fitness_test.cc LIBS chainlab_worker LABELS unit)
chainlab_test(motors_test SOURCES motors_test.cc LIBS chainlab_worker LABELS unit)
chainlab_test(sensors_test SOURCES sensors_test.cc LIBS chainlab_worker LABELS integration)
chainlab_test(robot_world_test SOURCES robot_world_test.cc LIBS chainlab_worker LABELS integration)
chainlab_test(evaluate_test SOURCES evaluate_test.cc LIBS chainlab_worker LABELS integration)
target_link_libraries(evaluate_test PRIVATE nlohmann_json::nlohmann_json)
chainlab_test(scripted_test SOURCES scripted_test.cc LIBS chainlab_worker LABELS integration)
chainlab_test(scripted_fig1_test SOURCES scripted_fig1_test.cc LIBS chainlab_worker LABELS integration)
chainlab_test(null_evaluator_test SOURCES null_evaluator_test.cc LIBS chainlab_worker LABELS unit)

# Thousands of random-genome evaluations (~30 s): apart from evaluate_test, so that
# `ctest -LE slow` keeps the rest of it.
chainlab_test(evaluate_random_genomes_test SOURCES evaluate_random_genomes_test.cc LIBS chainlab_worker LABELS integration slow)
chainlab_test(numerics_fingerprint_test SOURCES numerics_fingerprint_test.cc LIBS chainlab_worker LABELS integration)
# The model description and its fingerprint: the defaults' pinned, each open choice moving it.
chainlab_test(model_description_test SOURCES model_description_test.cc LIBS chainlab_worker LABELS unit)
