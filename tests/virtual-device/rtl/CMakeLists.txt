# Tests of the SAR ADC RTL and its wrapper.
