find_package(GTest REQUIRED)
include(GoogleTest)

# radsearch_timeout(<var> <seconds>): a test's time limit, four times longer in a sanitizer
# build (RADSEARCH_SANITIZE), where the tests run several times slower.
function(radsearch_timeout var seconds)
  if(RADSEARCH_SANITIZE)
    math(EXPR seconds "${seconds} * 4")
  endif()
  set(${var} ${seconds} PARENT_SCOPE)
endfunction()
radsearch_timeout(RADSEARCH_GTEST_TIMEOUT 300)

# radsearch_test(<name> SOURCES ... LIBS ...): one gtest binary per source file under test.
function(radsearch_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${RADSEARCH_GTEST_TIMEOUT})
endfunction()

radsearch_test(support_scratch_dir_test SOURCES support/scratch_dir_test.cc)
radsearch_test(support_captured_log_test SOURCES support/captured_log_test.cc LIBS spdlog::spdlog)

add_subdirectory(common)
add_subdirectory(models)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(e2e)
add_subdirectory(deploy)
add_subdirectory(bench)
add_subdirectory(docs)
add_subdirectory(fuzz)
