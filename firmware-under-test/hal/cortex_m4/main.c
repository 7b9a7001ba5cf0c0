/* Target entry point: the C runtime is set up by startup_cortex_m4.c, then the firmware core runs. */
#include "fw_main.h"

int main(void)
{
    int status = fw_main();
    (void)status; /* nothing to report to without a radio link: a debugger reads it in r0 */
    for (;;) {
        __asm__ volatile("wfi");
    }
}
