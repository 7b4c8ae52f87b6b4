add_library(radsearch_tools_args lab_args.cc)
target_compile_definitions(radsearch_tools_args PRIVATE RADSEARCH_LAYOUT_DIR="${RADSEARCH_LAYOUT_DIR}")
target_link_libraries(radsearch_tools_args PUBLIC radsearch_sim CLI11::CLI11 absl::strings absl::status absl::statusor PRIVATE radsearch_store)

add_executable(radsearch-lab radsearch_lab.cc)
target_link_libraries(radsearch-lab PRIVATE radsearch_tools_args radsearch_eval radsearch_experiments CLI11::CLI11)

add_executable(radsearch-train radsearch_train.cc)
target_link_libraries(radsearch-train PRIVATE radsearch_rl radsearch_tools_args CLI11::CLI11 absl::str_format)
