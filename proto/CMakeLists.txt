# The public gRPC API (package radsearch.v1), generated once into radsearch_proto for
# server/ and client/, together with the standard health-checking protocol the clients
# use (grpc.health.v1, from Debian's grpc-proto).
set(RADSEARCH_PROTO ${CMAKE_CURRENT_SOURCE_DIR}/radsearch/v1/radsearch.proto)
set(HEALTH_PROTO_ROOT /usr/share/grpc-proto)
set(HEALTH_PROTO ${HEALTH_PROTO_ROOT}/grpc/health/v1/health.proto)
if(NOT EXISTS ${HEALTH_PROTO})
  message(FATAL_ERROR "${HEALTH_PROTO} is missing: install Debian's grpc-proto (deploy/install-deps.sh)")
endif()
set(GEN ${CMAKE_CURRENT_BINARY_DIR})

# radsearch_generate(<proto root> <proto file> <relative stem>): protoc + the gRPC plugin.
function(radsearch_generate root file stem)
  set(outs ${GEN}/${stem}.pb.cc ${GEN}/${stem}.pb.h ${GEN}/${stem}.grpc.pb.cc ${GEN}/${stem}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc
    ARGS --proto_path=${root} --cpp_out=${GEN} --grpc_out=${GEN}
         --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin> ${file}
    DEPENDS ${file}
    COMMENT "Generating ${stem}")
endfunction()

radsearch_generate(${CMAKE_CURRENT_SOURCE_DIR} ${RADSEARCH_PROTO} radsearch/v1/radsearch)
radsearch_generate(${HEALTH_PROTO_ROOT} ${HEALTH_PROTO} grpc/health/v1/health)

add_library(radsearch_proto
  ${GEN}/radsearch/v1/radsearch.pb.cc ${GEN}/radsearch/v1/radsearch.grpc.pb.cc
  ${GEN}/grpc/health/v1/health.pb.cc ${GEN}/grpc/health/v1/health.grpc.pb.cc)
target_include_directories(radsearch_proto PUBLIC ${GEN})
target_link_libraries(radsearch_proto PUBLIC gRPC::grpc++ protobuf::libprotobuf)
# Generated code is not ours to warn about.
target_compile_options(radsearch_proto PRIVATE -w)
set(RADSEARCH_PROTO_FILE ${RADSEARCH_PROTO} PARENT_SCOPE)
