# Tests of the analog chain.
