# Tests of the harness.
add_subdirectory(radio)

hil_add_test(config_test SOURCES config_test.cpp LIBS hil_harness)
hil_add_test(calibration_test SOURCES calibration_test.cpp LIBS hil_harness)
hil_add_test(characterize_test SOURCES characterize_test.cpp LIBS hil_harness TIMEOUT 300)
# These run build/bin/hil as a user would, over real processes.
hil_add_test(run_test SOURCES run_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(run_test hil)
add_subdirectory(reconstruction)
hil_add_test(pose_run_test SOURCES pose_run_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(pose_run_test hil)
hil_add_test(campaign_test SOURCES campaign_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(campaign_test hil)
hil_add_test(rig_config_test SOURCES rig_config_test.cpp LIBS hil_harness)
hil_add_test(rig_run_test SOURCES rig_run_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(rig_run_test hil)
hil_add_test(firmware_run_test SOURCES firmware_run_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(firmware_run_test hil)
