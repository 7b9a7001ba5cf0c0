// The host HAL backend: the firmware's hal.h implemented over a lockstep link to the harness.
// In virtual time, the firmware's "wait for interrupt" is a wait for the next event: each ADC scan of
// the current quantum is delivered at its own time; when none is left, the quantum's outputs (UART bytes,
// DAC writes, ADC configuration) go back to the harness and the HAL waits for the next quantum.
#pragma once

#include <string>

#include "hil/transport/link.hpp"

namespace hil::firmware_host {

// Gives the HAL its link before fw_main() runs (hal_init() does the handshake on it). With `forkable`
// (the link's context: a process node's), the HAL forks the firmware on a Fork frame.
void attach(hil::transport::Link link, std::string node_name, hil::transport::Context* forkable = nullptr);

// Runs the firmware (fw_main) on the attached link and returns its exit code. The HAL is detached after.
int run_firmware();

}  // namespace hil::firmware_host
