/* The firmware includes only its own headers and hal.h. */
#include "hil/transport/link.hpp"
