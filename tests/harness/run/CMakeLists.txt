# Tests of the run: scenario loading in process, then `build/bin/hil run` as a user runs it, over real processes.
hil_add_test(config_test SOURCES config_test.cpp LIBS hil_run)
hil_add_test(rig_config_test SOURCES rig_config_test.cpp LIBS hil_run)
foreach(t run_test pose_run_test rig_run_test)
  hil_add_test(${t} SOURCES ${t}.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
  add_dependencies(${t} hil)
endforeach()
hil_add_test(firmware_run_test SOURCES firmware_run_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 900)
add_dependencies(firmware_run_test hil)
