# Tests of the report library: CSV, plots, JUnit, statistics.
hil_add_test(report_test SOURCES report_test.cpp LIBS hil_report)
hil_add_test(output_folder_test SOURCES output_folder_test.cpp LIBS hil_report)
hil_add_test(child_process_test SOURCES child_process_test.cpp LIBS hil_report nlohmann_json::nlohmann_json OpenSSL::Crypto)
hil_add_test(pcapng_test SOURCES pcapng_test.cpp LIBS hil_report)
hil_add_test(long_streams_test SOURCES long_streams_test.cpp LIBS hil_report)
# Node processes cloned by a fork server per program (the node programs serve their own clones).
hil_add_test(node_starter_test SOURCES node_starter_test.cpp LIBS hil_report)
add_dependencies(node_starter_test hil-rig)
