add_library(radsearch_server_common auth.cc grpc_server.cc identity.cc log_budget.cc log_text.cc metrics.cc
  periodic_task.cc proto_convert.cc raw_message.cc redis_client.cc secure_random.cc work_pool.cc
  status_util.cc tls.cc)
target_include_directories(radsearch_server_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radsearch_server_common PUBLIC radsearch_proto radsearch_sim
  radsearch_estimate radsearch_nn gRPC::grpc++ gRPC::grpc++_reflection spdlog::spdlog absl::status
  absl::statusor absl::strings absl::time OpenSSL::Crypto PkgConfig::HIREDIS prometheus-cpp::pull prometheus-cpp::core nlohmann_json::nlohmann_json)
