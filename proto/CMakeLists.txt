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
add_library(sabodem_proto ${GEN_SRCS})
target_include_directories(sabodem_proto PUBLIC ${GEN})
target_link_libraries(sabodem_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
