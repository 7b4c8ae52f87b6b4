foreach(t call line_detector planner_client retry_pacer survey_log trainer_client load_generator)
  radsearch_test(client_${t}_test SOURCES ${t}_test.cc
                 LIBS radsearch_client radsearch_planner radsearch_trainer)
endforeach()

radsearch_test(client_radsearch_main_test SOURCES radsearch_main_test.cc
               LIBS radsearch_planner radsearch_trainer nlohmann_json::nlohmann_json)
add_dependencies(client_radsearch_main_test radsearch)
target_compile_definitions(client_radsearch_main_test PRIVATE RADSEARCH_CLI_BIN="$<TARGET_FILE:radsearch>"
  RADSEARCH_TLS_DIR="${PROJECT_SOURCE_DIR}/tests/data/tls")
