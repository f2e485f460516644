# The one contract: generated C++ is a build product (never committed).
set(SABODEM_PROTOS
  ${CMAKE_CURRENT_SOURCE_DIR}/sabodem/v1/case.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/sabodem/v1/service.proto)
set(GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${GEN})
set(GEN_SRCS)
foreach(p ${SABODEM_PROTOS})
  get_filename_component(stem ${p} NAME_WE)
  list(APPEND GEN_SRCS ${GEN}/sabodem/v1/${stem}.pb.cc ${GEN}/sabodem/v1/${stem}.grpc.pb.cc)
endforeach()
get_target_property(GRPC_CPP_PLUGIN gRPC::grpc_cpp_plugin LOCATION)
add_custom_command(
  OUTPUT ${GEN_SRCS}
  COMMAND protobuf::protoc
    --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
    --cpp_out=${GEN}
    --grpc_out=${GEN}
    --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
    --fatal_warnings
    ${SABODEM_PROTOS}
  DEPENDS ${SABODEM_PROTOS}
  COMMENT "protoc: sabodem/v1")
# google.rpc.Status and its error details (BadRequest, ...), the standard rich error model: the
# .proto files come from Debian's golang-github-gogo-googleapis-dev (plain proto3, no gogo
# options); the generated C++ is ours, built here like our own.
find_path(GOOGLEAPIS_PROTO_DIR google/rpc/error_details.proto
  PATHS /usr/share/gocode/src/github.com/gogo/googleapis NO_DEFAULT_PATH)
if(NOT GOOGLEAPIS_PROTO_DIR)
  message(FATAL_ERROR "google/rpc/error_details.proto not found: install Debian's "
    "golang-github-gogo-googleapis-dev (deploy/install-deps.sh does)")
endif()
set(RPC_PROTOS ${GOOGLEAPIS_PROTO_DIR}/google/rpc/status.proto
  ${GOOGLEAPIS_PROTO_DIR}/google/rpc/error_details.proto)
set(RPC_SRCS ${GEN}/google/rpc/status.pb.cc ${GEN}/google/rpc/error_details.pb.cc)
add_custom_command(
  OUTPUT ${RPC_SRCS}
  COMMAND protobuf::protoc --proto_path=${GOOGLEAPIS_PROTO_DIR} --cpp_out=${GEN} ${RPC_PROTOS}
  DEPENDS ${RPC_PROTOS}
  COMMENT "protoc: google/rpc")
add_library(sabodem_proto ${GEN_SRCS} ${RPC_SRCS})
target_include_directories(sabodem_proto PUBLIC ${GEN})
target_link_libraries(sabodem_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
