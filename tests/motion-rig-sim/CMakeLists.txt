hil_add_test(motion_law_test SOURCES motion_law_test.cpp LIBS hil_rig)
