# Tests of the analog chain.
hil_add_test(analog_rng_test SOURCES rng_test.cpp LIBS hil_analog)
hil_add_test(analog_butterworth_test SOURCES butterworth_test.cpp LIBS hil_analog)
hil_add_test(analog_chain_test SOURCES analog_chain_test.cpp LIBS hil_analog TIMEOUT 300)
