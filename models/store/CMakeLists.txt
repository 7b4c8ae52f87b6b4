add_library(radsearch_store model_store.cc shipped_data.cc)
target_link_libraries(radsearch_store PUBLIC radsearch_nn nlohmann_json::nlohmann_json absl::strings absl::str_format)
