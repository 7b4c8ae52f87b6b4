add_library(radsearch_server_common grpc_server.cc log_budget.cc periodic_task.cc proto_convert.cc
  status_util.cc tls.cc)
target_include_directories(radsearch_server_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radsearch_server_common PUBLIC radsearch_proto radsearch_sim
  radsearch_estimate radsearch_nn gRPC::grpc++ gRPC::grpc++_reflection spdlog::spdlog absl::status
  absl::statusor absl::strings absl::time)
