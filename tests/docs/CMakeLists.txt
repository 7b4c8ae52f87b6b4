# The experiment patches that docs/experiments/README.md tells a reader to apply.
add_test(NAME docs_experiment_patches
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/experiment_patches_test.sh
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_experiment_patches PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)

# Every relative link and file path that README.md and docs/ name exists.
add_test(NAME docs_links
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/doc_links_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_links PROPERTIES TIMEOUT 60)

# The Python client of docs/api.md, run as written against a real planner.
add_test(NAME docs_api_client
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/api_client_test.py
                 $<TARGET_FILE:radsearch-planner> ${PROJECT_SOURCE_DIR})
radsearch_timeout(timeout 180)
set_tests_properties(docs_api_client PROPERTIES TIMEOUT ${timeout})
