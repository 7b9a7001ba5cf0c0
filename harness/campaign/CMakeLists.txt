# hil_campaign: seeded, parallel, sharded, resumable campaigns of runs and their reports (docs/campaigns.md).
add_library(hil_campaign STATIC
  src/campaign.cpp
  src/campaign_files.cpp
  src/campaign_report.cpp
  src/trial_calibration.cpp
  src/fault_space.cpp
  src/fault_trial.cpp
  src/fault_report.cpp)
target_include_directories(hil_campaign PUBLIC include)
target_link_libraries(hil_campaign PUBLIC hil_faults hil_calibrate hil_run hil_report)
