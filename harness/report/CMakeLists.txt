# hil_report: what every job writes with: whole files written atomically, CSV, SVG/PNG plots, digests.
add_library(hil_report STATIC
  src/child_process.cpp
  src/file_io.cpp
  src/junit.cpp
  src/node_starter.cpp
  src/output_folder.cpp
  src/pcapng.cpp
  src/plot.cpp
  src/spill_file.cpp
  src/statistics.cpp)
target_include_directories(hil_report PUBLIC include)
target_link_libraries(hil_report PUBLIC OpenSSL::Crypto PRIVATE hil_transport)
