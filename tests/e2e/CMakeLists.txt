# A whole search driven from Python (Debian's python3-grpcio) against radsearch-planner.
add_test(NAME e2e_python_planner
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_e2e_test.py
                 $<TARGET_FILE:radsearch-planner> ${PROJECT_SOURCE_DIR}/proto)
radsearch_timeout(timeout 120)
set_tests_properties(e2e_python_planner PROPERTIES TIMEOUT ${timeout})

# The lab's search and the planner's over loopback: the same moves and the same stop.
radsearch_test(e2e_lab_planner_agreement_test SOURCES lab_planner_agreement_test.cc
               LIBS radsearch_client radsearch_planner radsearch_eval)
target_compile_definitions(e2e_lab_planner_agreement_test PRIVATE
  RADSEARCH_LAYOUT_DIR="${RADSEARCH_LAYOUT_DIR}")
