# `hil calibrate` end to end on the paper unit and the ideal unit.
hil_add_test(calibrate_run_test SOURCES calibrate_run_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto Eigen3::Eigen TIMEOUT 900)
add_dependencies(calibrate_run_test hil)
