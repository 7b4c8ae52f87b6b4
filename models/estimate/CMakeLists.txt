add_library(radsearch_estimate ml_estimator.cc poisson_profile.cc running_estimator.cc source_plane.cc
  source_posterior.cc)
target_link_libraries(radsearch_estimate PUBLIC radsearch_sim Eigen3::Eigen)
