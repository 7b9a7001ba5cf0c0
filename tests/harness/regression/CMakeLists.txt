# Tests of the regression layer, through `build/bin/hil` as a user runs it.
hil_add_test(expectations_test SOURCES expectations_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(expectations_test hil)
