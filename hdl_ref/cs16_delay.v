// cs16_delay.v -- N-cycle shift register for side-band data (n, nl, lobe) that travels next
// to the pipeline. N = 0 is a wire. No reset: the data is qualified by the pipeline's valid.
`timescale 1ns/1ps
`default_nettype none
module cs16_delay #(
    parameter integer W = 8,
    parameter integer N = 1
) (
    input  wire         clk,
    input  wire [W-1:0] d,
    output wire [W-1:0] q
);
    generate
        if (N == 0) begin : g_wire
            assign q = d;
            /* verilator lint_off UNUSEDSIGNAL */
            wire unused_clk = clk;   // no registers in this configuration
            /* verilator lint_on UNUSEDSIGNAL */
        end else if (N == 1) begin : g_reg
            reg [W-1:0] r;
            always @(posedge clk) r <= d;
            assign q = r;
        end else begin : g_regs
            // flat shift register, newest entry in the low W bits
            reg [W*N-1:0] sr;
            always @(posedge clk) sr <= {sr[W*(N-1)-1:0], d};
            assign q = sr[W*N-1 -: W];
        end
    endgenerate
endmodule
`default_nettype wire
