# The planner and trainer gRPC servers; they link radsearch_proto and the models/ libraries.
add_subdirectory(common)
add_subdirectory(planner)
add_subdirectory(trainer)
