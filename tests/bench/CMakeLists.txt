find_package(benchmark REQUIRED)

# Speed figures live here, not in the tests: run build/tests/bench/radsearch-bench-sim.
add_executable(radsearch-bench-sim sim_benchmark.cc)
target_link_libraries(radsearch-bench-sim PRIVATE radsearch_eval benchmark::benchmark)
target_include_directories(radsearch-bench-sim PRIVATE ${PROJECT_SOURCE_DIR})
# A smoke run so that the benchmark keeps building and running; its timings are not checked.
add_test(NAME bench_sim_smoke COMMAND radsearch-bench-sim --benchmark_min_time=0.01)

add_executable(radsearch-bench-bayes bayes_benchmark.cc)
target_link_libraries(radsearch-bench-bayes PRIVATE radsearch_policy benchmark::benchmark)
target_include_directories(radsearch-bench-bayes PRIVATE ${PROJECT_SOURCE_DIR})
add_test(NAME bench_bayes_smoke COMMAND radsearch-bench-bayes --benchmark_filter=BM_BayesDecision/10 --benchmark_min_time=0.01)

add_executable(radsearch-bench-navigator navigator_benchmark.cc)
target_link_libraries(radsearch-bench-navigator PRIVATE radsearch_rl benchmark::benchmark)
target_include_directories(radsearch-bench-navigator PRIVATE ${PROJECT_SOURCE_DIR})
add_test(NAME bench_navigator_smoke COMMAND radsearch-bench-navigator --benchmark_filter=BM_NavigatorDecision/10 --benchmark_min_time=0.01)

add_executable(radsearch-bench-planner planner_benchmark.cc)
target_link_libraries(radsearch-bench-planner PRIVATE radsearch_planner radsearch_client CLI11::CLI11)
target_include_directories(radsearch-bench-planner PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(radsearch-bench-planner PRIVATE
  RADSEARCH_TLS_DIR="${PROJECT_SOURCE_DIR}/tests/data/tls")
add_test(NAME bench_planner_smoke COMMAND radsearch-bench-planner --sessions 100 --seconds 0.5 --searches 5
         --heavy-sessions 1)

add_executable(radsearch-bench-fleet fleet_benchmark.cc)
target_link_libraries(radsearch-bench-fleet PRIVATE radsearch_planner radsearch_client CLI11::CLI11)
target_include_directories(radsearch-bench-fleet PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(radsearch-bench-fleet radsearch-planner)
target_compile_definitions(radsearch-bench-fleet PRIVATE
  RADSEARCH_PLANNER_BIN="$<TARGET_FILE:radsearch-planner>"
  RADSEARCH_HAPROXY_CFG="${PROJECT_SOURCE_DIR}/deploy/proxy/haproxy.cfg")
add_test(NAME bench_fleet_smoke COMMAND radsearch-bench-fleet --seconds 0.3 --sessions 8 --rebuilds 2)
