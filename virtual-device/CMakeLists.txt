# virtual-device: sensors, analog chains, the Verilated SAR ADC, DAC, UART and radio modem.
add_subdirectory(rtl)  # hil_adc_rtl (Verilated SystemVerilog) and hil_sar_adc (its C++ wrapper)

# The analog chain: sensor transfer, noise, gain stage, Sallen-Key low-pass.
add_library(hil_analog STATIC
  src/rng.cpp
  src/butterworth.cpp
  src/analog_chain.cpp)
target_include_directories(hil_analog PUBLIC include)
target_link_libraries(hil_analog PUBLIC hil_proto Eigen3::Eigen)

# The device node: analog chains + Verilated ADC + DAC + radio modem, stepped in lockstep.
add_library(hil_device STATIC
  src/sensor_model.cpp
  src/adc_errors.cpp
  src/radio_modem.cpp
  src/fault_schedule.cpp
  src/device_faults.cpp
  src/device_node.cpp)
target_include_directories(hil_device PUBLIC include)
target_link_libraries(hil_device PUBLIC hil_analog hil_sar_adc hil_adc_waveform hil_transport)

add_executable(hil-device src/main.cpp)
target_link_libraries(hil-device PRIVATE hil_device)

# Device profiles, beside the executables so that `hil` finds them by name.
file(GLOB HIL_PROFILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/profiles/*.yaml)
foreach(profile ${HIL_PROFILES})
  get_filename_component(profile_name ${profile} NAME)
  configure_file(${profile} ${CMAKE_BINARY_DIR}/share/hil/profiles/${profile_name} COPYONLY)
endforeach()
