# hil_run: scenario files, the lockstep coordinator of the three nodes and the run's outputs.
add_library(hil_run STATIC
  src/fault_section.cpp
  src/rig_outputs.cpp
  src/run_faults.cpp
  src/run_phases.cpp
  src/radio_section.cpp
  src/branch_pipe.cpp
  src/runner.cpp
  src/scenario.cpp
  src/summary_schema.cpp
  src/waveform_trace.cpp
  src/run_streams.cpp)
target_include_directories(hil_run PUBLIC include)
target_link_libraries(hil_run
  PUBLIC hil_analysis hil_radio hil_report hil_rig hil_device hil_transport yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE fw_hal_host fw_core)
