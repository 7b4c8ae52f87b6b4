set(RADSEARCH_TEST_DEFS RADSEARCH_LAYOUT_DIR="${RADSEARCH_LAYOUT_DIR}")

foreach(t geometry area radiation_field shortest_paths node_visibility search_state search_env scenarios
        site_layouts)
  radsearch_test(sim_${t}_test SOURCES sim/${t}_test.cc LIBS radsearch_sim)
  target_compile_definitions(sim_${t}_test PRIVATE ${RADSEARCH_TEST_DEFS})
endforeach()

foreach(t ml_estimator poisson_profile running_estimator source_plane source_posterior)
  radsearch_test(estimate_${t}_test SOURCES estimate/${t}_test.cc LIBS radsearch_estimate)
  target_compile_definitions(estimate_${t}_test PRIVATE ${RADSEARCH_TEST_DEFS})
endforeach()

foreach(t gradient_policy uniform_policy oracle_policy policy_registry policy_setting bayes_settings
        detector_window)
  radsearch_test(policy_${t}_test SOURCES policy/${t}_test.cc LIBS radsearch_policy radsearch_eval)
  target_compile_definitions(policy_${t}_test PRIVATE ${RADSEARCH_TEST_DEFS})
endforeach()

foreach(t search_session candidate_grid_cache)
  radsearch_test(session_${t}_test SOURCES session/${t}_test.cc LIBS radsearch_session)
endforeach()

foreach(t search_runner evaluator machine text_map search_json)
  radsearch_test(eval_${t}_test SOURCES eval/${t}_test.cc LIBS radsearch_eval)
  target_compile_definitions(eval_${t}_test PRIVATE ${RADSEARCH_TEST_DEFS})
endforeach()


radsearch_test(tools_radsearch_train_test SOURCES tools/radsearch_train_test.cc
               LIBS radsearch_policy nlohmann_json::nlohmann_json)
add_dependencies(tools_radsearch_train_test radsearch-train)
target_compile_definitions(tools_radsearch_train_test PRIVATE
  RADSEARCH_TRAIN_BIN="$<TARGET_FILE:radsearch-train>" ${RADSEARCH_TEST_DEFS})

radsearch_test(tools_radsearch_lab_test SOURCES tools/radsearch_lab_test.cc
               LIBS nlohmann_json::nlohmann_json)
add_dependencies(tools_radsearch_lab_test radsearch-lab)
target_compile_definitions(tools_radsearch_lab_test PRIVATE
  RADSEARCH_LAB_BIN="$<TARGET_FILE:radsearch-lab>" ${RADSEARCH_TEST_DEFS}
  RADSEARCH_PRETRAINED_DIR="${PROJECT_SOURCE_DIR}/models/pretrained")

foreach(t activation adam binary_io conv2d dense denormals max_pool model_file network_spec q_network)
  radsearch_test(nn_${t}_test SOURCES nn/${t}_test.cc LIBS radsearch_nn)
endforeach()

foreach(t config_json double_dqn_trainer epsilon_schedule fine_tune imitation_trainer replay_buffer
        train_config worker_pool)
  radsearch_test(rl_${t}_test SOURCES rl/${t}_test.cc LIBS radsearch_rl)
endforeach()
target_compile_definitions(rl_fine_tune_test PRIVATE RADSEARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

radsearch_test(policy_dqn_policy_test SOURCES policy/dqn_policy_test.cc LIBS radsearch_policy radsearch_eval)

radsearch_test(store_model_store_test SOURCES store/model_store_test.cc LIBS radsearch_store)
radsearch_test(store_shipped_data_test SOURCES store/shipped_data_test.cc LIBS radsearch_store)

radsearch_test(policy_bayes_policy_test SOURCES policy/bayes_policy_test.cc LIBS radsearch_policy radsearch_eval)
target_compile_definitions(policy_bayes_policy_test PRIVATE ${RADSEARCH_TEST_DEFS})

foreach(t metrics svg_plot reproduce sites)
  radsearch_test(experiments_${t}_test SOURCES experiments/${t}_test.cc LIBS radsearch_experiments)
  target_compile_definitions(experiments_${t}_test PRIVATE ${RADSEARCH_TEST_DEFS})
endforeach()

# The whole reproduction in its reduced form, as CI runs it.
add_test(NAME tools_reproduce_quick
         COMMAND radsearch-lab reproduce --quick --out ${CMAKE_CURRENT_BINARY_DIR}/reproduce-quick)
radsearch_timeout(timeout 300)
set_tests_properties(tools_reproduce_quick PROPERTIES TIMEOUT ${timeout})
