# motion-rig-sim: truth kinematics of the motion rig: analytic laws, calibration motions and locomotion
# tasks, or the DMC-1410 servo's achieved motion (exact piecewise propagation, SUNDIALS CVODE as the
# reference); the oven; the virtual VICON reference.
add_library(hil_rig STATIC
  src/motion_law.cpp
  src/rig_node.cpp
  src/shapes.cpp
  src/servo.cpp
  src/servo_exact.cpp
  src/calibration_motions.cpp
  src/oven.cpp
  src/locomotion.cpp
  src/vicon.cpp
  src/servo_trajectory.cpp
  src/truth_source.cpp
  src/recorded_motion.cpp)
target_include_directories(hil_rig PUBLIC include)
target_link_libraries(hil_rig PUBLIC hil_proto hil_transport hil_analog Eigen3::Eigen
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunlinsoldense_shared)

add_executable(hil-rig src/main.cpp)
target_link_libraries(hil-rig PRIVATE hil_rig)
