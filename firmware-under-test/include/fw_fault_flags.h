/*
 * Bits of the status packet's fault_flags field (uint16, docs/radio-protocol.md; reserved in v1, the
 * assignment proposed in docs/firmware.md, "Fault flags"). A receiver ignores bits it does not know.
 */
#ifndef FW_FAULT_FLAGS_H
#define FW_FAULT_FLAGS_H

#define FW_FAULT_NVM_INVALID 0x0001u          /* NVM image missing or corrupt: running on nominal values */
#define FW_FAULT_WATCHDOG_RESET 0x0002u       /* the last reset was by the watchdog */
#define FW_FAULT_THERMAL_SATURATED 0x0004u    /* thermal zeroing not converged: an offset beyond the DAC span */
#define FW_FAULT_PLAUSIBILITY 0x0008u         /* any plausibility check failed (OR of bits 4..14) */
#define FW_FAULT_STUCK 0x0010u                /* some channel stuck (no code change for N scans) */
#define FW_FAULT_RAIL 0x0020u                 /* some channel at a rail for N scans */
#define FW_FAULT_OUT_OF_RANGE 0x0040u         /* some channel beyond its physical limits for N scans */
#define FW_FAULT_NOISY 0x0080u                /* some channel's noise estimate above its limit */
#define FW_FAULT_CHANNEL(channel) ((unsigned)(0x0100u << (channel))) /* channel 0..6 failed a check */
#define FW_FAULT_CHANNEL_MASK 0x7F00u
#define FW_FAULT_THERMAL_OUT_OF_RANGE 0x8000u /* temperature outside the thermal table (offsets clamped) */

#endif /* FW_FAULT_FLAGS_H */
