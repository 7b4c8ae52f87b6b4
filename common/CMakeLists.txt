# What the servers, the client and the tools share.
# Early-return macros for absl::Status (header-only; the models/ libraries use them too).
add_library(radsearch_status INTERFACE)
target_include_directories(radsearch_status INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(radsearch_status INTERFACE absl::status absl::statusor)

# The command-line kit: option checks, --seed and --version, points, nodes and layouts.
add_library(radsearch_command_line command_line.cc)
target_compile_definitions(radsearch_command_line PRIVATE RADSEARCH_LAYOUT_DIR="${RADSEARCH_LAYOUT_DIR}")
target_link_libraries(radsearch_command_line PUBLIC radsearch_sim CLI11::CLI11 absl::strings
  absl::status absl::statusor PRIVATE radsearch_store)
