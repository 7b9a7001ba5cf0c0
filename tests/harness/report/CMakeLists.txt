# Tests of the report library: CSV, plots, JUnit, statistics.
hil_add_test(report_test SOURCES report_test.cpp LIBS hil_report)
