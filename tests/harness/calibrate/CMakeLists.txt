# `hil calibrate` end to end on the paper unit.
hil_add_test(calibrate_run_test SOURCES calibrate_run_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 900)
add_dependencies(calibrate_run_test hil)
