# `hil campaign` and `hil merge` end to end.
hil_add_test(campaign_test SOURCES campaign_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 300)
add_dependencies(campaign_test hil)

# A real one-node Slurm cluster runs the documented array script; its merged shards must equal an
# unsharded run. Skipped (exit 77) where Slurm is not installed (scripts/bootstrap.sh --with-slurm).
add_test(NAME campaign.slurm_smoke COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm-smoke.sh)
set_tests_properties(campaign.slurm_smoke PROPERTIES
  ENVIRONMENT "HIL=${CMAKE_BINARY_DIR}/bin/hil" SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE)

# Fault campaigns: outcomes against golden twins, -j, transports, resume, merge, bad fault spaces.
hil_add_test(fault_campaign_test SOURCES fault_campaign_test.cpp LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto TIMEOUT 600)
add_dependencies(fault_campaign_test hil)
