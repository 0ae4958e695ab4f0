# tests/integration: real master and worker processes over real sockets.
# Shared helpers (processes by PID, bounded waits, temp dirs, SQLite reads): process_harness.h.
chainlab_test(run_command_test SOURCES run_command_test.cc LIBS chainlab_master chainlab_worker LABELS integration)
# Five full runs of the small campaign, SIGKILLed masters and restarts: 35-60 s.
chainlab_test(campaign_determinism_test SOURCES campaign_determinism_test.cc LIBS chainlab_master chainlab_worker LABELS integration slow)
# A raw ZeroMQ DEALER against a real master; one full campaign at the end: ~15 s.
chainlab_test(master_protocol_test SOURCES master_protocol_test.cc LIBS chainlab_master chainlab_worker LABELS integration)
# Worker supervisors and masters stopped and killed mid-campaign: four full runs, 30-40 s.
chainlab_test(worker_lifecycle_test SOURCES worker_lifecycle_test.cc LIBS chainlab_master chainlab_worker LABELS integration slow)
# CurveZMQ: a listed worker's campaign (~20 s) and three refused workers (~5 s each).
chainlab_test(curve_auth_test SOURCES curve_auth_test.cc LIBS chainlab_master chainlab_worker LABELS integration slow)
add_subdirectory(bundle)
add_subdirectory(container)
add_subdirectory(keys)
add_subdirectory(netns)
add_subdirectory(slurm)
add_subdirectory(ssh)
add_subdirectory(systemd)
# Speculation leaves no trace in the lineage: eight full runs of a two-run campaign (K 1..8, 1 or 3
# evaluators) and one with three SIGKILLed masters and a killed evaluator: ~40 s.
chainlab_test(speculation_test SOURCES speculation_test.cc LIBS chainlab_master chainlab_worker LABELS integration slow)
# The hostile worker of hostile_worker_test: the wire protocol through the generated classes only.
add_executable(hostile_worker hostile_worker.cc)
target_link_libraries(hostile_worker PRIVATE chainlab_proto cppzmq)
# Hostile workers against a real master and an honest worker: four small campaigns, ~60 s.
chainlab_test(hostile_worker_test SOURCES hostile_worker_test.cc LIBS chainlab_master chainlab_worker LABELS integration slow)
target_compile_definitions(hostile_worker_test PRIVATE CHAINLAB_HOSTILE_WORKER="$<TARGET_FILE:hostile_worker>")
add_dependencies(hostile_worker_test hostile_worker)
# The same bits on every CPU kind: four small campaigns (some as an older CPU would run them), refusals
# at the door, a wait, and an evaluation longer than the worker timeout: ~90 s.
chainlab_test(numerics_test SOURCES numerics_test.cc LIBS chainlab_master chainlab_worker LABELS integration slow)
target_compile_definitions(numerics_test PRIVATE CHAINLAB_HOSTILE_WORKER="$<TARGET_FILE:hostile_worker>")
add_dependencies(numerics_test hostile_worker)
# chainlab grow: two grown campaigns against the ones created so (speculation, a SIGKILLed master
# between), refusals, and the lock against a running master: ~60 s.
chainlab_test(growth_test SOURCES growth_test.cc LIBS chainlab_master chainlab_worker LABELS integration slow)
# Variants (docs/config.md, "Variants"): three variants run, SIGKILLed, resumed and grown by a fourth
# against the campaign created with four; a variant alone, and a campaign without variants, against
# the same runs of the four: ~60 s.
chainlab_test(variants_test SOURCES variants_test.cc LIBS chainlab_master chainlab_worker LABELS integration slow)
# Lifting a cut-off (chainlab forgive): a key let in again by a running master, one small campaign
# and its reference (~90 s); a lift honoured at a master's start, by worker id (~20 s).
chainlab_test(cut_off_lift_test SOURCES cut_off_lift_test.cc LIBS chainlab_master chainlab_worker nlohmann_json::nlohmann_json LABELS integration slow)
target_compile_definitions(cut_off_lift_test PRIVATE CHAINLAB_HOSTILE_WORKER="$<TARGET_FILE:hostile_worker>")
add_dependencies(cut_off_lift_test hostile_worker)
