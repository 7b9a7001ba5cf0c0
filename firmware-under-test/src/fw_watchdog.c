#include "fw_watchdog.h"

#include <stddef.h>

#include "fw_assert.h"
#include "fw_error.h"

bool fw_watchdog_should_kick(const fw_watchdog_progress_t *at_last_kick, const fw_watchdog_progress_t *now)
{
    FW_ASSERT(at_last_kick != NULL && now != NULL);
    if (now->sampling) {
        /* Counters wrap: "changed" is progress, since the ring holds far fewer than 2^32 scans. */
        return now->scans_accepted != at_last_kick->scans_accepted && now->scans_pending == 0u;
    }
    return now->loop_iterations != at_last_kick->loop_iterations;
}

int fw_watchdog_check_timeout(uint32_t timeout_us, uint32_t scan_period_us)
{
    if (scan_period_us == 0u) {
        return FW_ERR_ARG;
    }
    uint64_t needed = (uint64_t)scan_period_us * FW_WATCHDOG_MIN_TIMEOUT_SCANS;
    return (uint64_t)timeout_us >= needed ? FW_OK : FW_ERR_ARG;
}

void fw_watchdog_policy_reset(fw_watchdog_policy_t *policy, const fw_watchdog_progress_t *initial)
{
    FW_ASSERT(policy != NULL && initial != NULL);
    policy->at_last_kick = *initial;
    policy->kicks = 0u;
}

bool fw_watchdog_policy_step(fw_watchdog_policy_t *policy, const fw_watchdog_progress_t *now)
{
    FW_ASSERT(policy != NULL && now != NULL);
    if (!fw_watchdog_should_kick(&policy->at_last_kick, now)) {
        return false;
    }
    policy->at_last_kick = *now;
    ++policy->kicks;
    return true;
}
