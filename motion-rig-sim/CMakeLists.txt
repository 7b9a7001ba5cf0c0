# motion-rig-sim: truth kinematics of the motion rig (analytic laws in this version; the servo model
# integrated with SUNDIALS CVODE comes with the rig-fidelity work).
add_library(hil_rig STATIC
  src/motion_law.cpp
  src/rig_node.cpp)
target_include_directories(hil_rig PUBLIC include)
target_link_libraries(hil_rig PUBLIC hil_proto hil_transport Eigen3::Eigen)

add_executable(hil-rig src/main.cpp)
target_link_libraries(hil-rig PRIVATE hil_rig)
