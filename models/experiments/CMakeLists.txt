add_library(radsearch_experiments metrics.cc reproduce.cc sites.cc svg_plot.cc)
target_link_libraries(radsearch_experiments PUBLIC radsearch_eval radsearch_rl radsearch_store
  absl::str_format absl::strings)
