add_library(radsearch_estimate ml_estimator.cc poisson_profile.cc running_estimator.cc source_plane.cc
  source_posterior.cc)
target_link_libraries(radsearch_estimate PUBLIC radsearch_sim Eigen3::Eigen)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # The AVX-512 false positive of the top-level CMakeLists in its -Wuninitialized form:
  # GCC 12 reports it where Eigen's vectorised log is not inlined (the posterior's
  # closed-form intensity integrals).
  set_source_files_properties(source_posterior.cc PROPERTIES COMPILE_OPTIONS
    -Wno-uninitialized)
endif()
