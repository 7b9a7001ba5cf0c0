# Tests of the run: scenario loading in process, then `build/bin/hil run` as a user runs it, over real processes.
hil_add_test(config_test SOURCES config_test.cpp LIBS hil_run)
hil_add_test(rig_config_test SOURCES rig_config_test.cpp LIBS hil_run)
hil_add_test(run_streams_test SOURCES run_streams_test.cpp LIBS hil_run nlohmann_json::nlohmann_json OpenSSL::Crypto)
foreach(t run_test pose_run_test rig_run_test node_loss_test)
  hil_add_test(${t} SOURCES ${t}.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
  add_dependencies(${t} hil)
endforeach()
# Past the device clock's wrap, and SIGTERM during the analysis (LongRun.* is left out under the sanitizers).
hil_add_test(long_run_test SOURCES long_run_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 900)
add_dependencies(long_run_test hil)
hil_add_test(leftovers_test SOURCES leftovers_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto)
add_dependencies(leftovers_test hil)
hil_add_test(firmware_run_test SOURCES firmware_run_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 900)
add_dependencies(firmware_run_test hil)
hil_add_test(bad_input_test SOURCES bad_input_test.cpp LIBS hil_run nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(bad_input_test hil)

# A short soak: 20 device s of the servo bench with every process's RSS and descriptors sampled, and the
# summary's counters checked (scripts/soak.py; the 30-minute soak is a benchmark, docs/reliability.md).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME soak.short
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/soak.py
                 ${PROJECT_SOURCE_DIR}/scenarios/bench_combined_60deg_0p5m_1hz.yaml --duration 20
                 --hil ${CMAKE_BINARY_DIR}/bin/hil --out ${CMAKE_CURRENT_BINARY_DIR}/soak-short --interval 0.2 --check)
set_tests_properties(soak.short PROPERTIES TIMEOUT 300)

# summary.json's schema held to real runs' summaries.
hil_add_test(summary_schema_test SOURCES summary_schema_test.cpp LIBS hil_run nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(summary_schema_test hil)

# `hil run --trace`: the FST read back with fst2vcd (gtkwave) and each conversion's bits checked.
hil_add_test(waveform_test SOURCES waveform_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(waveform_test hil)
# The faults: list and --fault (docs/fault-injection.md).
hil_add_test(fault_section_test SOURCES fault_section_test.cpp LIBS hil_run)
# A run's faults: routing, refusals, confirmations, and whole runs with faults.
hil_add_test(run_faults_test SOURCES run_faults_test.cpp LIBS hil_run nlohmann_json::nlohmann_json)
# A fault trial's pose taken from its golden twin when the inputs are the twin's (RunOptions::pose_twin_dir).
hil_add_test(pose_from_twin_test SOURCES pose_from_twin_test.cpp LIBS hil_run nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
# Forking a run's nodes at a quantum (RunOptions::fork_nodes_at_ns): the same bits as without.
hil_add_test(fork_run_test SOURCES fork_run_test.cpp LIBS hil_run nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(fork_run_test hil)
hil_add_test(branch_run_test SOURCES branch_run_test.cpp LIBS hil_run nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(branch_run_test hil)
hil_add_test(fault_run_test SOURCES fault_run_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(fault_run_test hil)
