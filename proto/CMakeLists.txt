# hil_proto: the generated C++ for the cross-process contract (package hil.v1).
add_library(hil_proto STATIC)
protobuf_generate(
  TARGET hil_proto
  LANGUAGE cpp
  PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/hil/v1/frames.proto
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(hil_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(hil_proto PUBLIC protobuf::libprotobuf)
