# hil_transport: lockstep links over ZeroMQ (inproc, ipc, tcp). ZeroMQ stays private: the API speaks hil.v1.
add_library(hil_transport STATIC
  src/link.cpp
  src/node.cpp)
target_include_directories(hil_transport PUBLIC include)
target_link_libraries(hil_transport PUBLIC hil_proto PRIVATE cppzmq PkgConfig::LIBZMQ CLI11::CLI11 Threads::Threads)
