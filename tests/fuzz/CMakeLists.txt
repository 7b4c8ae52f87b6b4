# Fuzz targets (tests/fuzz/fuzz_target.h). The test suite runs each through standalone_main.cc
# on its committed corpus and a fixed number of seeded mutations; with RADSEARCH_LIBFUZZER=ON
# and clang (deploy/fuzz.sh) each is a libFuzzer binary for long runs.
option(RADSEARCH_LIBFUZZER "build the fuzz targets as libFuzzer binaries (clang only)" OFF)

# With it, the whole build should be instrumented too (deploy/fuzz.sh configures clang with
# RADSEARCH_SANITIZE=ON and -fsanitize=fuzzer-no-link), so that libFuzzer sees the coverage of
# the code under test.

# radsearch_fuzz(<name> LIBS ...): tests/fuzz/<name>_fuzzer.cc, corpus tests/fuzz/corpus/<name>.
function(radsearch_fuzz name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  set(target fuzz_${name})
  if(RADSEARCH_LIBFUZZER)
    add_executable(${target} ${name}_fuzzer.cc)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${name}_fuzzer.cc standalone_main.cc)
    radsearch_timeout(fuzz_timeout 120)
    add_test(NAME ${target} COMMAND ${target} --runs 2000 --seed 1
             ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(${target} PROPERTIES TIMEOUT ${fuzz_timeout})
  endif()
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${F_LIBS})
endfunction()

radsearch_fuzz(layout LIBS radsearch_sim)
radsearch_fuzz(model_file LIBS radsearch_nn radsearch_policy)
radsearch_fuzz(planner_request LIBS radsearch_planner)
radsearch_fuzz(survey_log LIBS radsearch_client)
radsearch_fuzz(job_journal LIBS radsearch_trainer)
