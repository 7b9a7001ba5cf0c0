# The science of the PC side: the reconstruction's algorithms (hil_reconstruction), and hil_analysis, which
# applies them to a run (pose against the truth, calibration from averaged windows, characterisation).
add_subdirectory(reconstruction)

add_library(hil_analysis STATIC
  src/calibration.cpp
  src/characterize.cpp
  src/pose_comparison.cpp
  src/displacement_candidates.cpp)
target_include_directories(hil_analysis PUBLIC include)
target_link_libraries(hil_analysis
  PUBLIC hil_radio hil_reconstruction hil_report hil_rig hil_device nlohmann_json::nlohmann_json)
