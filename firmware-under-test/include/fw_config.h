/*
 * Build-time defaults of the firmware core. Each can be overridden with -DNAME=value on the compiler
 * command line; fw_main.c checks the combinations it depends on with _Static_assert.
 */
#ifndef FW_CONFIG_H
#define FW_CONFIG_H

/* ADC scan period: one timer-triggered scan of the 7 mux inputs every 5 ms = 200 Hz per channel. */
#ifndef FW_SCAN_PERIOD_US
#define FW_SCAN_PERIOD_US 5000u
#endif

/* Scans per sample packet: 4 scans = 20 ms per packet, 57 bytes, 2850 B/s (docs/radio-protocol.md). */
#ifndef FW_SCANS_PER_PACKET
#define FW_SCANS_PER_PACKET 4u
#endif

/* A status packet after every 200 accepted scans: one per second at the default scan period. At another
 * scan period (the set-rate command) the count is scaled so that status packets stay once a second. */
#ifndef FW_STATUS_PERIOD_SCANS
#define FW_STATUS_PERIOD_SCANS 200u
#endif

/* Thermal zeroing re-trims a gyro's DAC only when the ideal code is more than this many codes away from
 * the one in effect; the digital correction takes the remainder either way (docs/firmware.md). */
#ifndef FW_DAC_RETRIM_HYSTERESIS_CODES
#define FW_DAC_RETRIM_HYSTERESIS_CODES 4u
#endif

/* Code written to every gyro reference trim DAC at start: the middle of the 8-bit range. */
#ifndef FW_DAC_MID_CODE
#define FW_DAC_MID_CODE 128u
#endif

/* Scans the ISR can buffer before the main loop drains them (32 = 160 ms); a power of two. */
#ifndef FW_SCAN_RING
#define FW_SCAN_RING 32u
#endif

/* Bytes of packets waiting for the UART (1024 = about 350 ms of traffic at 2880 B/s). */
#ifndef FW_TX_QUEUE_BYTES
#define FW_TX_QUEUE_BYTES 1024u
#endif

/* Firmware version reported in status packets. */
#ifndef FW_VERSION_MAJOR
#define FW_VERSION_MAJOR 0u
#endif
#ifndef FW_VERSION_MINOR
#define FW_VERSION_MINOR 2u
#endif

#endif /* FW_CONFIG_H */
