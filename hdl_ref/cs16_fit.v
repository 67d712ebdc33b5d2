// cs16_fit.v -- zero-extend or truncate an unsigned bus to a parameterized width.
//
// Verilog-2005 forbids zero-width replications ({0{1'b0}}), so every place that needs
// "resize this parameter-dependent bus" goes through this one helper. Truncation drops the
// high bits; callers use it only where the value is known to fit (or where wrap-around is
// the intended behaviour).
`timescale 1ns/1ps
`default_nettype none
module cs16_fit #(
    parameter integer W_IN  = 8,
    parameter integer W_OUT = 8
) (
    // Truncation discards the high input bits by design.
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [W_IN-1:0]  i,
    /* verilator lint_on UNUSEDSIGNAL */
    output wire [W_OUT-1:0] o
);
    generate
        if (W_OUT > W_IN) begin : g_extend
            assign o = {{(W_OUT - W_IN){1'b0}}, i};
        end else begin : g_trunc
            assign o = i[W_OUT-1:0];
        end
    endgenerate
endmodule
`default_nettype wire
