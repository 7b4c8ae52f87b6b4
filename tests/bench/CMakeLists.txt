find_package(benchmark REQUIRED)

# Speed figures live here, not in the tests: run build/tests/bench/radsearch-bench-sim.
add_executable(radsearch-bench-sim sim_benchmark.cc)
target_link_libraries(radsearch-bench-sim PRIVATE radsearch_eval benchmark::benchmark)
target_include_directories(radsearch-bench-sim PRIVATE ${PROJECT_SOURCE_DIR})
# A smoke run so that the benchmark keeps building and running; its timings are not checked.
add_test(NAME bench_sim_smoke COMMAND radsearch-bench-sim --benchmark_min_time=0.01)
