# harness/: the PC side, a folder per job, each its own library (docs/architecture.md). Listed bottom-up:
# a library may use the ones above it in this list, never the ones below.
add_subdirectory(report)     # hil_report: files, child processes, CSV, plots, JUnit, statistics
add_subdirectory(radio)      # hil_radio: the radio decoder, the receiver, the downlink, the NVM image
add_subdirectory(analysis)   # hil_reconstruction, hil_analysis: reconstruction, pose, calibration, characterisation
add_subdirectory(run)        # hil_run: scenarios and the lockstep run with its outputs
add_subdirectory(calibrate)  # hil_calibrate: a unit calibrated through the loop
add_subdirectory(faults)     # hil_faults: fault outcomes against the golden twin
add_subdirectory(campaign)   # hil_campaign: campaigns and their reports
add_subdirectory(regression) # hil_regression: expectations, suites, golden runs
add_subdirectory(cli)        # hil, hil-bench
