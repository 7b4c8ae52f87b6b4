add_library(radsearch_eval
  evaluator.cc
  machine.cc
  search_json.cc
  search_runner.cc
  text_map.cc
)
target_link_libraries(radsearch_eval
  PUBLIC radsearch_session radsearch_policy radsearch_estimate radsearch_sim nlohmann_json::nlohmann_json
         absl::str_format Threads::Threads)
