// A run may use the radio and the device.
#include "hil/radio/decoder.hpp"
#include "hil/device/rng.hpp"
