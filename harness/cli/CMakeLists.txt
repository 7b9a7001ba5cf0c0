# The command lines: `hil` (one file per subcommand) and `hil-bench` (docs/performance.md).
add_executable(hil
  src/main.cpp
  src/run_command.cpp
  src/characterize_command.cpp
  src/calibrate_command.cpp
  src/campaign_command.cpp
  src/merge_command.cpp
  src/radio_decode_command.cpp
  src/test_command.cpp
  src/diff_command.cpp
  src/radio_replay_command.cpp)
target_link_libraries(hil PRIVATE hil_regression hil_campaign hil_faults hil_calibrate hil_run hil_analysis CLI11::CLI11)
# `hil run` starts the nodes from its own folder: build them with it.
add_dependencies(hil hil-rig hil-device hil-firmware hil-firmware-scan4ms)

add_executable(hil-bench src/bench_main.cpp src/bench_fault_campaign.cpp)
target_link_libraries(hil-bench PRIVATE hil_run CLI11::CLI11)
add_dependencies(hil-bench hil-rig hil-device hil-firmware)
