hil_add_test(radio_modem_test SOURCES radio_modem_test.cpp LIBS hil_device)
hil_add_test(sensor_model_test SOURCES sensor_model_test.cpp LIBS hil_device)
hil_add_test(device_thermal_test SOURCES device_thermal_test.cpp LIBS hil_device hil_harness)
