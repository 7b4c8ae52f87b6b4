# A whole search driven from Python (Debian's python3-grpcio) against radsearch-planner.
add_test(NAME e2e_python_planner
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_e2e_test.py
                 $<TARGET_FILE:radsearch-planner> ${PROJECT_SOURCE_DIR}/proto)
radsearch_timeout(timeout 120)
set_tests_properties(e2e_python_planner PROPERTIES TIMEOUT ${timeout})
