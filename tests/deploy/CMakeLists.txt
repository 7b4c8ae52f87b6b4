# The deploy scripts and the install rules, run as shell scripts.
add_test(NAME deploy_seed_store
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/seed_store_test.sh ${PROJECT_SOURCE_DIR})
add_test(NAME deploy_install
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
add_test(NAME deploy_kubernetes_manifests
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/kubernetes/manifests_test.sh
                 ${PROJECT_SOURCE_DIR})
radsearch_timeout(timeout 120)
set_tests_properties(deploy_seed_store deploy_install deploy_kubernetes_manifests
                     PROPERTIES TIMEOUT ${timeout})

# The fleet through the shipped haproxy configuration: Redis, three planner processes, haproxy,
# two trainer workers.
radsearch_test(deploy_proxy_haproxy_test SOURCES proxy/haproxy_test.cc
               LIBS radsearch_planner radsearch_client radsearch_rl)
add_dependencies(deploy_proxy_haproxy_test radsearch-planner radsearch-trainer)
target_compile_definitions(deploy_proxy_haproxy_test PRIVATE
  RADSEARCH_PLANNER_BIN="$<TARGET_FILE:radsearch-planner>"
  RADSEARCH_TRAINER_BIN="$<TARGET_FILE:radsearch-trainer>"
  RADSEARCH_HAPROXY_CFG="${PROJECT_SOURCE_DIR}/deploy/proxy/haproxy.cfg")
