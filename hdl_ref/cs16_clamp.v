// cs16_clamp.v -- stage `clamp` of docs/datapath.md, one register stage.
//
//   b = 0 if m >= 2^F, else 2^F - m      UQ7.F -> UQ1.F, exact
`timescale 1ns/1ps
`default_nettype none
module cs16_clamp #(
    parameter F = 16
) (
    input  wire         clk,
    input  wire         rst,
    input  wire         in_valid,
    input  wire [F+6:0] m,
    output reg          out_valid,
    output reg  [F:0]   b
);
    wire         ge_one = |m[F+6:F];           // m >= 2^F
    wire [F:0]   one    = {1'b1, {F{1'b0}}};
    wire [F:0]   b_next = ge_one ? {(F + 1){1'b0}} : (one - {1'b0, m[F-1:0]});

    always @(posedge clk) begin
        if (rst) out_valid <= 1'b0;
        else     out_valid <= in_valid;
        if (in_valid) b <= b_next;
    end
endmodule
`default_nettype wire
