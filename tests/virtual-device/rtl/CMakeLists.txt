# The SAR ADC: Verilated RTL driven through its C++ wrapper (analog half included).
hil_add_test(sar_adc_test SOURCES sar_adc_test.cpp LIBS hil_sar_adc)
# The traced copy of the ADC that writes `hil run --trace`'s waveforms.
hil_add_test(adc_waveform_test SOURCES adc_waveform_test.cpp LIBS hil_adc_waveform)
