// cs16_delay.v -- N-cycle shift register for side-band data (n, nl, lobe) that travels next
// to the pipeline. N = 0 is a wire. No reset: the data is qualified by the pipeline's valid.
`timescale 1ns/1ps
`default_nettype none
`begin_keywords "1364-2005"
module cs16_delay #(
    parameter W = 8,
    parameter N = 1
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
        end else begin : g_regs
            reg [W-1:0] sr [0:N-1];
            integer k;
            always @(posedge clk) begin
                sr[0] <= d;
                for (k = 1; k < N; k = k + 1)
                    sr[k] <= sr[k-1];
            end
            assign q = sr[N-1];
        end
    endgenerate
endmodule
`end_keywords
`default_nettype wire
