# bench/: Google Benchmark programs. Figures and commands are in the README.
find_package(benchmark REQUIRED)
add_executable(evaluation_bench evaluation_bench.cc)
target_link_libraries(evaluation_bench PRIVATE chainlab_sim benchmark::benchmark)
# bench/numerics_cost.sh runs it with and without the libm pin (common/numerics_pin.h).

add_executable(inprocess_campaign inprocess_campaign.cc)
# The campaign's climbers with the simulator in the same process: the distributed run's reference.
target_link_libraries(inprocess_campaign PRIVATE chainlab_campaign chainlab_sim)
