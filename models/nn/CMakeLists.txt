add_library(radsearch_nn
  activation.cc
  adam.cc
  binary_io.cc
  conv2d.cc
  dense.cc
  max_pool.cc
  model_file.cc
  network_spec.cc
  q_network.cc
)
target_include_directories(radsearch_nn PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radsearch_nn PUBLIC Eigen3::Eigen absl::status absl::statusor absl::strings)
# Eigen's own threading is slower than one thread at these sizes; parallelism is ours.
target_compile_definitions(radsearch_nn PUBLIC EIGEN_DONT_PARALLELIZE)
