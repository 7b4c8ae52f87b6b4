# PlannerClient / TrainerClient, the load generator, and the radsearch CLI.
add_library(radsearch_client line_detector.cc load_generator.cc planner_client.cc retry_pacer.cc
  survey_log.cc trainer_client.cc)
target_include_directories(radsearch_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radsearch_client PUBLIC radsearch_server_common radsearch_eval
  radsearch_command_line gRPC::grpc++ absl::strings)

# The radsearch commands, one file each (cli/command.h).
add_library(radsearch_cli cli/bench.cc cli/cli_common.cc cli/estimate.cc cli/finetune.cc
  cli/health.cc cli/job_output.cc cli/jobs.cc cli/models.cc cli/policies.cc cli/search.cc
  cli/survey.cc)
target_link_libraries(radsearch_cli PUBLIC radsearch_client radsearch_command_line CLI11::CLI11
  nlohmann_json::nlohmann_json)

add_executable(radsearch radsearch_main.cc)
target_link_libraries(radsearch PRIVATE radsearch_cli)
