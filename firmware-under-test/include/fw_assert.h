/* Firmware assertion: a violated invariant goes to the HAL's hook (a test failure on the host). */
#ifndef FW_ASSERT_H
#define FW_ASSERT_H

#include "hal.h"

#define FW_ASSERT(expr) ((expr) ? (void)0 : hal_assert_failed(__FILE__, __LINE__, #expr))

#endif /* FW_ASSERT_H */
