# Tests of the reconstruction and calibration algorithms (no device, no transport).
hil_add_test(nautical_test SOURCES nautical_test.cpp LIBS hil_reconstruction)
hil_add_test(sample_interpolation_test SOURCES sample_interpolation_test.cpp LIBS hil_reconstruction)
hil_add_test(lobatto_test SOURCES lobatto_test.cpp LIBS hil_reconstruction)
hil_add_test(calibration_fit_test SOURCES calibration_fit_test.cpp LIBS hil_reconstruction)
# The algorithm on ideal sampled signals of the paper's test motions (analytic laws from hil_rig).
hil_add_test(reconstruction_test SOURCES reconstruction_test.cpp LIBS hil_reconstruction hil_rig)
hil_add_test(long_record_test SOURCES long_record_test.cpp LIBS hil_reconstruction)
# The record streamed through stores: the same bits as held in vectors.
hil_add_test(streamed_interpolation_test SOURCES streamed_interpolation_test.cpp LIBS hil_reconstruction)
# The serial vector operations compiled here against SUNDIALS's own, bit for bit.
hil_add_test(serial_vector_ops_test SOURCES serial_vector_ops_test.cpp LIBS hil_reconstruction)
