# hil_reconstruction: the PC side's science (paper section II.A and II.D): least-squares calibration,
# orientation by eq. 1 with CVODE, double integration by adaptive Gauss-Lobatto quadrature, nautical angles.
add_library(hil_reconstruction STATIC
  src/calibration_fit.cpp
  src/nautical.cpp
  src/reconstruction.cpp
  src/sample_interpolation.cpp
  src/serial_vector_ops.cpp
  src/streamed_interpolation.cpp)
target_include_directories(hil_reconstruction PUBLIC include)
target_link_libraries(hil_reconstruction
  PUBLIC Eigen3::Eigen SUNDIALS::nvecserial_shared
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::sunnonlinsolfixedpoint_shared)
