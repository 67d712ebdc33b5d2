// cs16_pipeline.v -- top of the reference RTL of the cs_16 datapath (docs/datapath.md).
//
// Stages, one register stage each:
//   1 submul  d = 2^F_IN - x,  m = round(n*d, F_IN+4, F_MUL, RND_MUL)     cs16_submul
//   2 clamp   b = m >= 1 ? 0 : 1 - m                                      cs16_clamp
//   3..6 sq1..sq4  s_k = round(s_{k-1}^2, 2F_{k-1}, F_SQk, RND_SQk)        cs16_square
//   7 nl      (HAS_NL)   t = round(s_4*nl, F_SQ4+F_NLIN, F_NL, RND_NL)    cs16_mulround
//   8 coef    (HAS_COEF) y = round(pre*c(n), ...), saturate / wrap         cs16_coef
//
// LATENCY = 6 + HAS_NL + HAS_COEF clock cycles from (in_valid, x, n, nl) to
// (out_valid, lobe, out). `lobe` (= s_4) is delayed so that it leaves together with `out`.
// `out` is the output of the last stage that exists:
//   HAS_COEF : UQ(I_OUT).F_OUT   (I_OUT + F_OUT bits)
//   HAS_NL   : UQ1.F_NL          (F_NL + 1 bits)
//   else     : UQ1.F_SQ4         (F_SQ4 + 1 bits, equal to lobe)
//
// Fully pipelined (one new input per cycle, no back-pressure). Reset is synchronous and
// active high; it clears the valid chain only (data registers are qualified by valid).
// Inputs: x in 0 ..= 2^F_IN, n in 16 ..= 1024, nl in 0 ..= 2^F_NLIN (ignored if !HAS_NL).
// Rounding codes: 0 trunc, 1 ceil, 2 half-up, 3 half-down, 4 half-even.
`timescale 1ns/1ps
`default_nettype none
module cs16_pipeline #(
    parameter         F_IN      = 16,
    parameter         F_MUL     = 16,
    parameter         RND_MUL   = 0,
    parameter         F_SQ1     = 16,
    parameter         RND_SQ1   = 0,
    parameter         F_SQ2     = 16,
    parameter         RND_SQ2   = 0,
    parameter         F_SQ3     = 16,
    parameter         RND_SQ3   = 0,
    parameter         F_SQ4     = 16,
    parameter         RND_SQ4   = 0,
    parameter         HAS_NL    = 0,
    parameter         F_NLIN    = 16,
    parameter         F_NL      = 16,
    parameter         RND_NL    = 0,
    parameter         HAS_COEF  = 0,
    parameter         C_FRAC    = 16,
    parameter         C_INT     = 8,
    parameter         COEF_KIND = 0,
    parameter [127:0] COEF_A    = 128'd0,
    parameter [127:0] COEF_B    = 128'd0,
    parameter         COEF_ROM  = "coef_rom.hex",
    parameter         F_OUT     = 16,
    parameter         I_OUT     = 8,
    parameter         RND_OUT   = 0,
    parameter         OVF_OUT   = 0
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             in_valid,
    input  wire [F_IN:0]    x,
    input  wire [10:0]      n,
    input  wire [F_NLIN:0]  nl,
    output wire             out_valid,
    output wire [F_SQ4:0]   lobe,
    output wire [((HAS_COEF != 0) ? (I_OUT + F_OUT) :
                  (HAS_NL   != 0) ? (F_NL + 1) : (F_SQ4 + 1)) - 1:0] out
);
    localparam LATENCY = 6 + ((HAS_NL != 0) ? 1 : 0) + ((HAS_COEF != 0) ? 1 : 0);
    localparam F_PRE   = (HAS_NL != 0) ? F_NL : F_SQ4;  // fraction bits into coef

    // ---- 1 submul, 2 clamp -----------------------------------------------------------------
    wire              v1, v2;
    wire [F_MUL+6:0]  m;
    wire [F_MUL:0]    b;

    cs16_submul #(.F_IN(F_IN), .F_MUL(F_MUL), .RND(RND_MUL)) u_submul (
        .clk(clk), .rst(rst), .in_valid(in_valid), .x(x), .n(n),
        .out_valid(v1), .m(m));

    cs16_clamp #(.F(F_MUL)) u_clamp (
        .clk(clk), .rst(rst), .in_valid(v1), .m(m),
        .out_valid(v2), .b(b));

    // ---- 3..6 sq1..sq4 ---------------------------------------------------------------------
    wire           v3, v4, v5, v6;
    wire [F_SQ1:0] s1;
    wire [F_SQ2:0] s2;
    wire [F_SQ3:0] s3;
    wire [F_SQ4:0] s4;

    cs16_square #(.F_PREV(F_MUL), .F(F_SQ1), .RND(RND_SQ1)) u_sq1 (
        .clk(clk), .rst(rst), .in_valid(v2), .s_in(b),  .out_valid(v3), .s_out(s1));
    cs16_square #(.F_PREV(F_SQ1), .F(F_SQ2), .RND(RND_SQ2)) u_sq2 (
        .clk(clk), .rst(rst), .in_valid(v3), .s_in(s1), .out_valid(v4), .s_out(s2));
    cs16_square #(.F_PREV(F_SQ2), .F(F_SQ3), .RND(RND_SQ3)) u_sq3 (
        .clk(clk), .rst(rst), .in_valid(v4), .s_in(s2), .out_valid(v5), .s_out(s3));
    cs16_square #(.F_PREV(F_SQ3), .F(F_SQ4), .RND(RND_SQ4)) u_sq4 (
        .clk(clk), .rst(rst), .in_valid(v5), .s_in(s3), .out_valid(v6), .s_out(s4));

    // lobe leaves together with out
    cs16_delay #(.W(F_SQ4 + 1), .N(LATENCY - 6)) u_dly_lobe (.clk(clk), .d(s4), .q(lobe));

    // ---- 7 nl (optional) -------------------------------------------------------------------
    wire           v7;
    wire [F_PRE:0] pre;   // input of coef = output of nl if present, else s4

    generate
        if (HAS_NL != 0) begin : g_nl
            wire [F_NLIN:0] nl_d;
            cs16_delay #(.W(F_NLIN + 1), .N(6)) u_dly_nl (.clk(clk), .d(nl), .q(nl_d));
            cs16_mulround #(.WA(F_SQ4 + 1), .FA(F_SQ4), .WB(F_NLIN + 1), .FB(F_NLIN),
                            .F(F_NL), .RND(RND_NL), .W_Y(F_NL + 1)) u_nl (
                .clk(clk), .rst(rst), .in_valid(v6), .a(s4), .b(nl_d),
                .out_valid(v7), .y(pre));
        end else begin : g_no_nl
            assign v7  = v6;
            assign pre = s4;
            // nl is not used by this configuration
            /* verilator lint_off UNUSEDSIGNAL */
            wire unused_nl = ^nl;
            /* verilator lint_on UNUSEDSIGNAL */
        end
    endgenerate

    // ---- 8 coef (optional) -----------------------------------------------------------------
    generate
        if (HAS_COEF != 0) begin : g_coef
            wire [10:0] n_d;
            cs16_delay #(.W(11), .N(LATENCY - 1)) u_dly_n (.clk(clk), .d(n), .q(n_d));
            cs16_coef #(.F_PRE(F_PRE), .C_FRAC(C_FRAC), .C_INT(C_INT),
                        .COEF_KIND(COEF_KIND), .COEF_A(COEF_A), .COEF_B(COEF_B),
                        .COEF_ROM(COEF_ROM), .F_OUT(F_OUT), .I_OUT(I_OUT),
                        .RND(RND_OUT), .OVF(OVF_OUT)) u_coef (
                .clk(clk), .rst(rst), .in_valid(v7), .pre(pre), .n(n_d),
                .out_valid(out_valid), .out(out));
        end else begin : g_no_coef
            assign out_valid = v7;
            assign out       = pre;
        end
    endgenerate
endmodule
`default_nettype wire
