# Tests of the radio decoder.
hil_add_test(radio_decoder_test SOURCES radio_decoder_test.cpp LIBS hil_radio fw_core fw_hal_null)
