# bench/: Google Benchmark programs. Figures and commands are in the README.
find_package(benchmark REQUIRED)
add_executable(evaluation_bench evaluation_bench.cc)
target_link_libraries(evaluation_bench PRIVATE chainlab_worker benchmark::benchmark)

add_executable(inprocess_campaign inprocess_campaign.cc)
target_link_libraries(inprocess_campaign PRIVATE chainlab_master)
