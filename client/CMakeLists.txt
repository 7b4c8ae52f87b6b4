# PlannerClient / TrainerClient, the load generator, and the radsearch CLI.
add_library(radsearch_client line_detector.cc load_generator.cc planner_client.cc retry_pacer.cc
  survey_log.cc trainer_client.cc)
target_include_directories(radsearch_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radsearch_client PUBLIC radsearch_server_common radsearch_eval
  radsearch_command_line gRPC::grpc++ absl::strings)

add_executable(radsearch radsearch_main.cc)
target_link_libraries(radsearch PRIVATE radsearch_client radsearch_command_line CLI11::CLI11
  nlohmann_json::nlohmann_json)
