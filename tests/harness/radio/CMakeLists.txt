# Tests of the radio decoder.
