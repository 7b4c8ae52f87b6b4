add_library(radsearch_planner model_registry.cc planner_server.cc planner_service.cc
  session_manager.cc session_store.cc)
target_link_libraries(radsearch_planner PUBLIC radsearch_server_common radsearch_session radsearch_policy
  radsearch_store radsearch_estimate spdlog::spdlog absl::str_format)

add_executable(radsearch-planner radsearch_planner_main.cc)
target_link_libraries(radsearch-planner PRIVATE radsearch_planner radsearch_command_line CLI11::CLI11)
