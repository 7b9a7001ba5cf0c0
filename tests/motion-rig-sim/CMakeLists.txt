# Tests of the motion rig.
