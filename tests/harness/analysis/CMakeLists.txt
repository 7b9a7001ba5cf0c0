# Tests of the analysis: the reconstruction's algorithms alone, then calibration and characterisation.
add_subdirectory(reconstruction)
hil_add_test(calibration_test SOURCES calibration_test.cpp LIBS hil_analysis)
hil_add_test(characterize_test SOURCES characterize_test.cpp LIBS hil_analysis hil_run TIMEOUT 300)
hil_add_test(displacement_candidates_test SOURCES displacement_candidates_test.cpp LIBS hil_analysis)
