# The SAR ADC: Verilated RTL driven through its C++ wrapper (analog half included).
hil_add_test(sar_adc_test SOURCES sar_adc_test.cpp LIBS hil_sar_adc)
