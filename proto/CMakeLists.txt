# The public gRPC API (package radsearch.v1) is generated here into one
# radsearch_proto library once the planner and trainer services land.
