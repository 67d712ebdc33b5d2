// cs16_mulround.v -- general unsigned multiply + round, one register stage.
//
//   y = round(a * b, FA + FB, F, RND)    a: UQ(WA-FA).FA, b: UQ(WB-FB).FB -> W_Y bits, frac F
//
// Used for stage `nl` (a = s_4 = lobe, b = nl_raw, both UQ1.x, result UQ1.F_nl, W_Y = F+1).
// W_Y must hold every result that can occur (the high bits are dropped otherwise).
`timescale 1ns/1ps
`default_nettype none
module cs16_mulround #(
    parameter WA  = 17,
    parameter FA  = 16,
    parameter WB  = 17,
    parameter FB  = 16,
    parameter F   = 16,
    parameter RND = 0,
    parameter W_Y = 17
) (
    input  wire           clk,
    input  wire           rst,
    input  wire           in_valid,
    input  wire [WA-1:0]  a,
    input  wire [WB-1:0]  b,
    output reg            out_valid,
    output reg  [W_Y-1:0] y
);
    wire [WA+WB-1:0] p = {{WB{1'b0}}, a} * {{WA{1'b0}}, b};
    wire [W_Y-1:0]   y_next;

    cs16_round #(.W_IN(WA + WB), .FROM(FA + FB), .TO(F), .MODE(RND), .W_OUT(W_Y))
        u_round (.p(p), .y(y_next));

    always @(posedge clk) begin
        if (rst) out_valid <= 1'b0;
        else     out_valid <= in_valid;
        if (in_valid) y <= y_next;
    end
endmodule
`default_nettype wire
