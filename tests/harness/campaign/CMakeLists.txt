# `hil campaign` and `hil merge` end to end.
hil_add_test(campaign_test SOURCES campaign_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(campaign_test hil)
