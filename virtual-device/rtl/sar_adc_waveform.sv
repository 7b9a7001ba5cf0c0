// sar_adc_waveform: the SAR ADC as it is traced into a waveform file (hil run --trace, docs/waveforms.md).
//
// This wrapper is Verilated separately, with FST tracing, into the traced model; untraced runs use
// sar_adc alone, untouched. It instantiates sar_adc with the same ports and adds, as real-valued
// inputs, the analog voltages the C++ side computes (the held voltage of the sample-and-hold and the
// three nodes of each analog chain), so that one FST file shows the digital and the analog side on one
// time axis. Only this module's signals are traced (sar_adc_waveform.vlt): the SAR register and the bit
// under test are brought up from the instance by name, so the file holds exactly the signals listed in
// docs/waveforms.md. A port added to sar_adc is added here too (the `.*` connection requires it).
module sar_adc_waveform (
    input  logic        clk,
    input  logic        rst_n,
    input  logic        trigger,
    input  logic [2:0]  last_channel,
    input  logic        comparator,
    input  logic [11:0] fault_stuck0_mask,  // the fault port, as sar_adc's (traced: a fault shows in the file)
    input  logic [11:0] fault_stuck1_mask,
    input  logic        fault_no_eoc,
    output logic [2:0]  mux_sel,
    output logic        sample,
    output logic [11:0] trial,
    output logic        busy,
    output logic        result_valid,
    output logic [2:0]  result_channel,
    output logic [11:0] result_code,
    output logic        scan_done,
    output logic        overrun,
    // Analog side, volts. Not used by the logic: they are here to be traced.
    /* verilator lint_off UNUSEDSIGNAL */
    input  real         held_v,           // sample-and-hold output (the voltage being converted)
    input  real         mux0_sensor_v, input real mux0_amplifier_v, input real mux0_filter_v,
    input  real         mux1_sensor_v, input real mux1_amplifier_v, input real mux1_filter_v,
    input  real         mux2_sensor_v, input real mux2_amplifier_v, input real mux2_filter_v,
    input  real         mux3_sensor_v, input real mux3_amplifier_v, input real mux3_filter_v,
    input  real         mux4_sensor_v, input real mux4_amplifier_v, input real mux4_filter_v,
    input  real         mux5_sensor_v, input real mux5_amplifier_v, input real mux5_filter_v,
    input  real         mux6_sensor_v, input real mux6_amplifier_v, input real mux6_filter_v
    /* verilator lint_on UNUSEDSIGNAL */
);

  sar_adc u_adc (.*);

  // The SAR register (the bits decided so far) and the one-hot bit under test: trial is their OR.
  // Traced, not read.
  /* verilator lint_off UNUSEDSIGNAL */
  logic [11:0] sar_register;
  logic [11:0] bit_under_test;
  /* verilator lint_on UNUSEDSIGNAL */
  assign sar_register   = u_adc.decided_code;
  assign bit_under_test = u_adc.trial_bit;

endmodule
