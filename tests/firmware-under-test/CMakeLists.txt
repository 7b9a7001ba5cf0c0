# Tests of the firmware core.
