# master/: the process that runs a campaign: the scheduler (one poll loop: leases, heartbeats,
# prefetch), the speculation pipeline and run queue, verification, the worker pool and its conduct,
# the ZAP gate, the progress line. It drives campaign/'s hill climbers and writes through store/; it
# shares only the evaluation contract with the worker (common/, proto/): it never simulates, so it
# neither includes worker/ nor links ODE (checked below and by tests/architecture_test.sh).
add_library(chainlab_master STATIC
  admission.cc
  cpu_bound.cc
  lease_book.cc
  metrics_text.cc
  progress.cc
  run_pipeline.cc
  run_queue.cc
  scheduler.cc
  scheduler_dispatch.cc
  scheduler_lifts.cc
  scheduler_messages.cc
  scheduler_metrics.cc
  scheduler_results.cc
  verification.cc
  worker_conduct.cc
  worker_counts.cc
  worker_pool.cc
  zap_handler.cc
)
target_link_libraries(chainlab_master PUBLIC chainlab_campaign chainlab_store chainlab_common chainlab_proto
                      chainlab_curve spdlog::spdlog cppzmq)

chainlab_forbid_simulator(chainlab_master)
