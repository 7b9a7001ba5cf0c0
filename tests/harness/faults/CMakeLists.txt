# The outcome classes on constructed runs of every class.
hil_add_test(outcome_test SOURCES outcome_test.cpp LIBS hil_faults)
