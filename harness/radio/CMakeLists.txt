# hil_radio: the PC side of the radio link (docs/radio-protocol.md): the packet decoder, the receiver's
# conversion to physical units, the downlink's commands and the firmware's NVM image.
add_library(hil_radio STATIC
  src/decoder.cpp
  src/downlink.cpp
  src/nvm_image.cpp
  src/pcapng_reader.cpp
  src/radio_channel.cpp
  src/radio_link.cpp
  src/radio_replay.cpp
  src/receiver.cpp)
target_include_directories(hil_radio PUBLIC include)
target_link_libraries(hil_radio PUBLIC hil_report hil_analog hil_proto Eigen3::Eigen nlohmann_json::nlohmann_json)
