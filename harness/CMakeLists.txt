# harness: receiver and radio decoder, scenarios, the run coordinator, the `hil` command.

# The PC side of the radio protocol (docs/radio-protocol.md).
add_library(hil_radio STATIC src/radio_decoder.cpp)
target_include_directories(hil_radio PUBLIC include)
