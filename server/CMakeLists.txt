# The planner and trainer gRPC servers land here (server/common, server/planner,
# server/trainer); they link radsearch_proto and the models/ libraries.
