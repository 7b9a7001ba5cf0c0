// sar_adc: the digital half of the device's 12-bit successive-approximation ADC.
//
// A one-cycle `trigger` starts a scan of mux inputs 0..last_channel in order. Per channel:
//   ACQUIRE_CYCLES cycles with `sample` high (the sample-and-hold tracks mux input `mux_sel`;
//   the hold instant is the rising clock edge at which `sample` falls), then
//   CODE_BITS bit cycles: `trial` drives the reference DAC and the comparator answer
//   (1 = held voltage >= trial DAC voltage) is registered at the next rising edge.
// The channel's code is presented with a one-cycle `result_valid`; after the last channel
// `scan_done` pulses in the same cycle. At the default 2 + 12 cycles a channel takes 14 cycles,
// a 7-channel scan 98 cycles from the trigger edge to the scan_done edge.
//
// A trigger that arrives while busy is not queued: it sets `overrun`, which stays high until
// the cycle after the scan's `scan_done` pulse, so it is read together with scan_done.
//
// Fault port (fault injection, docs/fault-injection.md; all inactive at 0, so a wrapper that leaves them
// unconnected gets the fault-free converter): fault_stuck0_mask / fault_stuck1_mask force bits of the SAR
// register (the trial code the reference DAC sees and the decided code that becomes result_code) to 0 / 1;
// fault_no_eoc holds a conversion at its last bit cycle, so its end (result_valid, scan_done) never comes
// while it is high: the controller stays busy and a trigger in that time sets overrun.
//
// The analog parts (mux, sample-and-hold, comparator, reference DAC) are outside this module.
module sar_adc #(
    parameter int unsigned ACQUIRE_CYCLES = 2
) (
    input  logic        clk,
    input  logic        rst_n,           // asynchronous, active low
    input  logic        trigger,         // one-cycle start pulse from the timer
    input  logic [2:0]  last_channel,    // static configuration: last mux input of a scan (0..6)
    input  logic        comparator,      // 1 = held voltage >= DAC(trial)
    output logic [2:0]  mux_sel,
    output logic        sample,          // sample-and-hold tracking (acquisition)
    output logic [11:0] trial,           // code applied to the reference DAC
    output logic        busy,
    output logic        result_valid,    // one-cycle pulse: result_channel/result_code valid
    output logic [2:0]  result_channel,
    output logic [11:0] result_code,
    output logic        scan_done,       // one-cycle pulse after the last channel's result
    output logic        overrun,         // a trigger was ignored during this scan
    input  logic [11:0] fault_stuck0_mask,  // SAR register bits stuck at 0 (0: none)
    input  logic [11:0] fault_stuck1_mask,  // SAR register bits stuck at 1 (0: none)
    input  logic        fault_no_eoc        // 1: the conversion does not end
);

  localparam int unsigned CODE_BITS = 12;
  localparam logic [2:0] HIGHEST_MUX_INPUT = 3'd6;  // seven inputs: 0..6
  localparam int unsigned ACQUIRE_COUNT_BITS = $clog2(ACQUIRE_CYCLES + 1);
  localparam logic [ACQUIRE_COUNT_BITS-1:0] LAST_ACQUIRE_COUNT =
      ACQUIRE_COUNT_BITS'(ACQUIRE_CYCLES - 1);

  typedef enum logic [1:0] {
    StateIdle,
    StateAcquire,
    StateConvert
  } state_e;

  state_e                        state;
  logic [2:0]                    channel;
  logic [ACQUIRE_COUNT_BITS-1:0] acquire_count;
  logic [CODE_BITS-1:0]          decided_code;  // bits above the current trial bit
  logic [CODE_BITS-1:0]          trial_bit;     // one-hot: the bit under test (0 outside convert)
  logic [CODE_BITS-1:0]          decided_bits;  // decided_code as the SAR register's flip-flops read
  logic [CODE_BITS-1:0]          next_code;
  logic                          scan_ends;

  assign mux_sel = channel;
  assign sample  = (state == StateAcquire);
  assign busy    = (state != StateIdle);
  assign trial   = ((decided_code | trial_bit) & ~fault_stuck0_mask) | fault_stuck1_mask;
  assign decided_bits = (decided_code & ~fault_stuck0_mask) | fault_stuck1_mask;

  // Keep the trial bit when the held voltage is at or above the trial DAC voltage.
  assign next_code = comparator ? trial : decided_bits;
  // An out-of-range last_channel still stops after the highest mux input.
  assign scan_ends = (channel == last_channel) || (channel == HIGHEST_MUX_INPUT);

  always_ff @(posedge clk or negedge rst_n) begin
    if (!rst_n) begin
      state          <= StateIdle;
      channel        <= 3'd0;
      acquire_count  <= '0;
      decided_code   <= '0;
      trial_bit      <= '0;
      result_valid   <= 1'b0;
      result_channel <= 3'd0;
      result_code    <= '0;
      scan_done      <= 1'b0;
      overrun        <= 1'b0;
    end else begin
      result_valid <= 1'b0;
      scan_done    <= 1'b0;
      // Cleared one cycle after it was reported with scan_done; a trigger in that
      // cycle finds the controller idle and starts a scan instead.
      if (scan_done) overrun <= 1'b0;

      unique case (state)
        StateIdle: begin
          if (trigger) begin
            state         <= StateAcquire;
            channel       <= 3'd0;
            acquire_count <= '0;
          end
        end

        StateAcquire: begin
          if (trigger) overrun <= 1'b1;
          if (acquire_count == LAST_ACQUIRE_COUNT) begin
            // Hold: the sample-and-hold opens at this edge; the MSB trial starts.
            state        <= StateConvert;
            decided_code <= '0;
            trial_bit    <= CODE_BITS'(1) << (CODE_BITS - 1);
          end else begin
            acquire_count <= acquire_count + 1'b1;
          end
        end

        StateConvert: begin
          if (trigger) overrun <= 1'b1;
          if (trial_bit[0] && fault_no_eoc) begin
            // The end of conversion does not come: hold the last bit cycle.
          end else if (trial_bit[0]) begin
            result_valid   <= 1'b1;
            result_channel <= channel;
            result_code    <= next_code;
            decided_code   <= '0;
            trial_bit      <= '0;
            if (scan_ends) begin
              state     <= StateIdle;
              scan_done <= 1'b1;
            end else begin
              state         <= StateAcquire;
              channel       <= channel + 3'd1;
              acquire_count <= '0;
            end
          end else begin
            decided_code <= next_code;
            trial_bit    <= trial_bit >> 1;
          end
        end

        default: state <= StateIdle;
      endcase
    end
  end

endmodule
