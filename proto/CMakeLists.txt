# proto/: the floor every module stands on. The cross-process contract (package hil.v1) and the wire that
# carries it (the lockstep link and node library, serial timing). Nothing here includes another module.

# hil_proto: the generated C++ for the contract.
add_library(hil_proto STATIC)
protobuf_generate(
  TARGET hil_proto
  LANGUAGE cpp
  PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/hil/v1/frames.proto
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(hil_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(hil_proto PUBLIC protobuf::libprotobuf)

# hil_transport: lockstep links over ZeroMQ (inproc, ipc, tcp). ZeroMQ stays private: the API speaks hil.v1.
add_library(hil_transport STATIC
  src/fault_window.cpp
  src/fork_server.cpp
  src/link.cpp
  src/node.cpp
  src/rig_batch.cpp)
target_include_directories(hil_transport PUBLIC include)
target_link_libraries(hil_transport PUBLIC hil_proto PRIVATE cppzmq PkgConfig::LIBZMQ CLI11::CLI11 Threads::Threads)

# The same contract for Python (harness/python's node SDK): build/python/hil_v1/frames_pb2.py.
set(HIL_PYTHON_OUT ${CMAKE_BINARY_DIR}/python)
add_custom_command(
  OUTPUT ${HIL_PYTHON_OUT}/hil_v1/frames_pb2.py ${HIL_PYTHON_OUT}/hil_v1/__init__.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${HIL_PYTHON_OUT}/hil_v1
  COMMAND protobuf::protoc --python_out=${HIL_PYTHON_OUT}/hil_v1 -I ${CMAKE_CURRENT_SOURCE_DIR}/hil/v1
          ${CMAKE_CURRENT_SOURCE_DIR}/hil/v1/frames.proto
  COMMAND ${CMAKE_COMMAND} -E touch ${HIL_PYTHON_OUT}/hil_v1/__init__.py
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hil/v1/frames.proto
  COMMENT "Generating the Python module of hil.v1")
add_custom_target(hil_proto_python ALL DEPENDS ${HIL_PYTHON_OUT}/hil_v1/frames_pb2.py)
