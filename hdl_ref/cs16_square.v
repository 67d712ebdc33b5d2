// cs16_square.v -- one squaring stage sq_k of docs/datapath.md, one register stage.
//
//   s_k = round(s_{k-1}^2, 2*F_PREV, F, RND)     UQ1.F_PREV -> UQ1.F
//
// The value never exceeds 1.0, so F+1 output bits always suffice.
`timescale 1ns/1ps
`default_nettype none
module cs16_square #(
    parameter F_PREV = 16,
    parameter F      = 16,
    parameter RND    = 0
) (
    input  wire          clk,
    input  wire          rst,
    input  wire          in_valid,
    input  wire [F_PREV:0] s_in,
    output reg           out_valid,
    output reg  [F:0]    s_out
);
    localparam W = F_PREV + 1;

    wire [2*W-1:0] p = {{W{1'b0}}, s_in} * {{W{1'b0}}, s_in};
    wire [F:0]     s_next;

    cs16_round #(.W_IN(2 * W), .FROM(2 * F_PREV), .TO(F), .MODE(RND), .W_OUT(F + 1))
        u_round (.p(p), .y(s_next));

    always @(posedge clk) begin
        if (rst) out_valid <= 1'b0;
        else     out_valid <= in_valid;
        if (in_valid) s_out <= s_next;
    end
endmodule
`default_nettype wire
