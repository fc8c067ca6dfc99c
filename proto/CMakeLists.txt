# At-rest formats (networks, configs, reports). Wire types for DDS live in idl/.
add_library(shoal_proto shoal/network.proto shoal/config.proto shoal/memory.proto)
add_library(shoal::proto ALIAS shoal_proto)
protobuf_generate(TARGET shoal_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)
target_include_directories(shoal_proto PUBLIC ${PROJECT_BINARY_DIR}/proto)
target_link_libraries(shoal_proto PUBLIC protobuf::libprotobuf)
