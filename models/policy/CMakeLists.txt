add_library(radsearch_policy
  bayes_policy.cc
  bayes_settings.cc
  detector_window.cc
  dqn_policy.cc
  gradient_policy.cc
  oracle_policy.cc
  policy_setting.cc
  policy_registry.cc
  uniform_policy.cc
)
target_link_libraries(radsearch_policy PUBLIC radsearch_sim radsearch_nn radsearch_store radsearch_estimate absl::status absl::statusor absl::strings)
target_compile_definitions(radsearch_policy PRIVATE
  RADSEARCH_PRETRAINED_DIR="${PROJECT_SOURCE_DIR}/models/pretrained")
