# virtual-device: sensors, analog chains, the Verilated SAR ADC, DAC, UART and radio modem.
add_subdirectory(rtl)  # hil_adc_rtl (Verilated SystemVerilog) and hil_sar_adc (its C++ wrapper)

# The analog chain: sensor transfer, noise, gain stage, Sallen-Key low-pass.
add_library(hil_analog STATIC
  src/rng.cpp
  src/butterworth.cpp
  src/analog_chain.cpp)
target_include_directories(hil_analog PUBLIC include)
target_link_libraries(hil_analog PUBLIC hil_proto Eigen3::Eigen)
