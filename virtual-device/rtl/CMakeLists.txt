# Filled in by the ADC work: hil_adc_rtl + hil_sar_adc.
