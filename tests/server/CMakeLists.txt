foreach(t log_budget log_text status_util proto_convert grpc_server periodic_task tls identity
    raw_message work_pool
    secure_random redis_client metrics)
  radsearch_test(server_common_${t}_test SOURCES common/${t}_test.cc
                 LIBS radsearch_server_common radsearch_client)
  target_compile_definitions(server_common_${t}_test PRIVATE
    RADSEARCH_TLS_DIR="${PROJECT_SOURCE_DIR}/tests/data/tls")
endforeach()

# Authentication, through a real planner.
radsearch_test(server_common_auth_test SOURCES common/auth_test.cc
               LIBS radsearch_planner radsearch_client)
target_compile_definitions(server_common_auth_test PRIVATE
  RADSEARCH_TLS_DIR="${PROJECT_SOURCE_DIR}/tests/data/tls")

foreach(t model_registry session_manager session_store planner_service planner_server)
  radsearch_test(server_planner_${t}_test SOURCES planner/${t}_test.cc
                 LIBS radsearch_planner radsearch_client)
endforeach()

foreach(t job_manager shared_job_queue trainer_service trainer_server)
  radsearch_test(server_trainer_${t}_test SOURCES trainer/${t}_test.cc
                 LIBS radsearch_trainer radsearch_client)
endforeach()
add_dependencies(server_trainer_trainer_server_test radsearch-trainer)
target_compile_definitions(server_trainer_trainer_server_test PRIVATE
  RADSEARCH_TRAINER_BIN="$<TARGET_FILE:radsearch-trainer>")

# The server binaries' command lines.
radsearch_test(server_planner_radsearch_planner_main_test
               SOURCES planner/radsearch_planner_main_test.cc)
add_dependencies(server_planner_radsearch_planner_main_test radsearch-planner)
target_compile_definitions(server_planner_radsearch_planner_main_test PRIVATE
  RADSEARCH_PLANNER_BIN="$<TARGET_FILE:radsearch-planner>")
radsearch_test(server_trainer_radsearch_trainer_main_test
               SOURCES trainer/radsearch_trainer_main_test.cc)
add_dependencies(server_trainer_radsearch_trainer_main_test radsearch-trainer)
target_compile_definitions(server_trainer_radsearch_trainer_main_test PRIVATE
  RADSEARCH_TRAINER_BIN="$<TARGET_FILE:radsearch-trainer>")
