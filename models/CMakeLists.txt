# Everything that is not networking: plain C++ libraries on Eigen, spdlog and abseil.
add_subdirectory(sim)
add_subdirectory(nn)
add_subdirectory(store)
add_subdirectory(estimate)
add_subdirectory(policy)
add_subdirectory(eval)
add_subdirectory(rl)
add_subdirectory(tools)
