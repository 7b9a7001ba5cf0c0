# harness: receiver and radio decoder, scenarios, the run coordinator, the `hil` command.

# The PC side of the radio protocol (docs/radio-protocol.md).
add_library(hil_radio STATIC src/radio_decoder.cpp)
target_include_directories(hil_radio PUBLIC include)

# Scenarios, the lockstep coordinator, the receiver and the run's outputs.
add_library(hil_harness STATIC
  src/calibration.cpp
  src/campaign.cpp
  src/campaign_report.cpp
  src/characterize.cpp
  src/child_process.cpp
  src/config.cpp
  src/downlink.cpp
  src/nvm_image.cpp
  src/pose_comparison.cpp
  src/receiver.cpp
  src/rig_outputs.cpp
  src/runner.cpp
  src/svg_plot.cpp)
target_include_directories(hil_harness PUBLIC include)
target_link_libraries(hil_harness
  PUBLIC hil_radio hil_transport hil_device hil_rig hil_reconstruction nlohmann_json::nlohmann_json
  PRIVATE fw_hal_host fw_core yaml-cpp OpenSSL::Crypto)

add_executable(hil src/main.cpp)
target_link_libraries(hil PRIVATE hil_harness CLI11::CLI11)
# `hil run` starts the nodes from its own folder: build them with it.
add_dependencies(hil hil-rig hil-device hil-firmware)

# build/bin/hil-bench: speed figures of the closed loop (docs/performance.md).
add_executable(hil-bench src/bench_main.cpp)
target_link_libraries(hil-bench PRIVATE hil_harness CLI11::CLI11)
add_dependencies(hil-bench hil-rig hil-device hil-firmware)
