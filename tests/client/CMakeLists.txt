foreach(t call line_detector planner_client retry_pacer survey_log trainer_client load_generator)
  radsearch_test(client_${t}_test SOURCES ${t}_test.cc
                 LIBS radsearch_client radsearch_planner radsearch_trainer)
endforeach()

# The radsearch binary against real servers: the tool as a whole, then each command (cli/).
foreach(t radsearch_main cli/search cli/survey cli/estimate cli/policies cli/models cli/health
        cli/finetune cli/jobs cli/bench cli/cli_common)
  string(REPLACE "/" "_" name "client_${t}_test")
  radsearch_test(${name} SOURCES ${t}_test.cc
                 LIBS radsearch_planner radsearch_trainer nlohmann_json::nlohmann_json)
  add_dependencies(${name} radsearch)
  target_compile_definitions(${name} PRIVATE RADSEARCH_CLI_BIN="$<TARGET_FILE:radsearch>"
    RADSEARCH_TLS_DIR="${PROJECT_SOURCE_DIR}/tests/data/tls")
endforeach()

radsearch_test(client_cli_job_output_test SOURCES cli/job_output_test.cc LIBS radsearch_cli)
