add_library(radsearch_sim
  area.cc
  geometry.cc
  radiation_field.cc
  scenarios.cc
  search_env.cc
  search_state.cc
  node_visibility.cc
  shortest_paths.cc
  site_layouts.cc
)
target_include_directories(radsearch_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radsearch_sim PUBLIC radsearch_status absl::status absl::statusor absl::strings)
