# hil_calibrate: the calibration procedures of paper II.D run through the whole loop (`hil calibrate`).
add_library(hil_calibrate STATIC
  src/calibrate.cpp)
target_include_directories(hil_calibrate PUBLIC include)
target_link_libraries(hil_calibrate PUBLIC hil_run hil_analysis)
