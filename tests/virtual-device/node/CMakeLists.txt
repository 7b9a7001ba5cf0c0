hil_add_test(radio_modem_test SOURCES radio_modem_test.cpp LIBS hil_device)
