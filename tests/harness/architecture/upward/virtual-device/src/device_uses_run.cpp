// The device must not know the harness.
#include "hil/run/runner.hpp"
