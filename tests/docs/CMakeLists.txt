# The experiment patches that docs/experiments/README.md tells a reader to apply.
add_test(NAME docs_experiment_patches
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/experiment_patches_test.sh
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_experiment_patches PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)
