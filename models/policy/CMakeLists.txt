add_library(radsearch_policy
  gradient_policy.cc
  oracle_policy.cc
  policy_registry.cc
  uniform_policy.cc
)
target_link_libraries(radsearch_policy PUBLIC radsearch_sim absl::status absl::statusor absl::strings)
