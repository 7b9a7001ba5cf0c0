// The device stands on the contract.
#include "hil/v1/frames.pb.h"
