// The report library is the harness's floor.
#include "hil/campaign/campaign.hpp"
