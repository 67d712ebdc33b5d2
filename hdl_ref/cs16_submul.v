// cs16_submul.v -- stages `sub` + `mul` of docs/datapath.md, one register stage.
//
//   d = 2^F_IN - x                          UQ1.F_IN, exact
//   m = round(n * d, F_IN + 4, F_MUL, RND)  UQ7.F_MUL (the /16 is the "+ 4"; m <= 64)
//
// x is UQ1.F_IN (0 ..= 2^F_IN), n is an 11-bit integer (16 ..= 1024).
`timescale 1ns/1ps
`default_nettype none
module cs16_submul #(
    parameter F_IN  = 16,
    parameter F_MUL = 16,
    parameter RND   = 0
) (
    input  wire             clk,
    input  wire             rst,       // synchronous, active high; clears out_valid
    input  wire             in_valid,
    input  wire [F_IN:0]    x,
    input  wire [10:0]      n,
    output reg              out_valid,
    output reg  [F_MUL+6:0] m
);
    localparam W_P = F_IN + 12;  // (F_IN+1) + 11

    wire [F_IN:0]    one = {1'b1, {F_IN{1'b0}}};
    wire [F_IN:0]    d   = one - x;
    wire [W_P-1:0]   p   = {{(F_IN + 1){1'b0}}, n} * {11'b0, d};
    wire [F_MUL+6:0] m_next;

    cs16_round #(.W_IN(W_P), .FROM(F_IN + 4), .TO(F_MUL), .MODE(RND), .W_OUT(F_MUL + 7))
        u_round (.p(p), .y(m_next));

    always @(posedge clk) begin
        if (rst) out_valid <= 1'b0;
        else     out_valid <= in_valid;
        if (in_valid) m <= m_next;
    end
endmodule
`default_nettype wire
