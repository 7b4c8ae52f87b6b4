add_library(radsearch_trainer fine_tune_job.cc job_manager.cc jobs.cc shared_job_queue.cc trainer_server.cc trainer_service.cc)
target_link_libraries(radsearch_trainer PUBLIC radsearch_server_common radsearch_rl
  radsearch_store spdlog::spdlog absl::str_format)

add_executable(radsearch-trainer radsearch_trainer_main.cc)
target_link_libraries(radsearch-trainer PRIVATE radsearch_trainer radsearch_command_line CLI11::CLI11)
