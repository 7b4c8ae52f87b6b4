add_executable(radsearch-lab radsearch_lab.cc)
target_link_libraries(radsearch-lab PRIVATE radsearch_command_line radsearch_eval radsearch_experiments CLI11::CLI11)

add_executable(radsearch-train radsearch_train.cc)
target_link_libraries(radsearch-train PRIVATE radsearch_rl radsearch_experiments radsearch_command_line CLI11::CLI11
  absl::str_format)
