# Tests of the harness, a folder per library (harness/<job>/ ↔ tests/harness/<job>/).
add_subdirectory(report)
add_subdirectory(radio)
add_subdirectory(analysis)
add_subdirectory(run)
add_subdirectory(calibrate)
add_subdirectory(campaign)
add_subdirectory(architecture)
add_subdirectory(python)
