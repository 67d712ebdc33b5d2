// cs16_coef.v -- stage `coef` of docs/datapath.md, one register stage.
//
//   c(n) = COEF_A * n + COEF_B                 (COEF_KIND 0, linear, exact)
//        = ROM[n - 16]                          (COEF_KIND 1, 1009 entries, $readmemh(COEF_ROM))
//          UQ(C_INT).C_FRAC, C_INT + C_FRAC bits
//   y    = round(pre * c(n), F_PRE + C_FRAC, F_OUT, RND)
//   out  = min(y, 2^(I_OUT+F_OUT) - 1)          (OVF 0, saturate)
//        = y mod 2^(I_OUT+F_OUT)                (OVF 1, wrap)
//          UQ(I_OUT).F_OUT
//
// pre is the previous stage's output, UQ1.F_PRE (<= 1.0). COEF_A / COEF_B are the raw
// quantized constants A_raw / B_raw (up to 128 bits; pass sized literals such as 64'd123
// for values above 2^31). The config guarantees c(n) fits C_INT + C_FRAC bits for every n in
// 16 ..= 1024; outside that range of n the ROM index wraps and the result is meaningless.
//
// The coefficient lookup / constant multiply-add is combinational in front of the product;
// the ROM is read asynchronously (LUT ROM / distributed RAM; initial $readmemh is the usual
// FPGA idiom for its contents). The ROM file holds 1009 hex words, entry i = c(16 + i).
`timescale 1ns/1ps
`default_nettype none
module cs16_coef #(
    parameter         F_PRE     = 16,
    parameter         C_FRAC    = 16,
    parameter         C_INT     = 8,
    parameter         COEF_KIND = 0,
    parameter [127:0] COEF_A    = 128'd0,
    parameter [127:0] COEF_B    = 128'd0,
    parameter         COEF_ROM  = "coef_rom.hex",
    parameter         F_OUT     = 16,
    parameter         I_OUT     = 8,
    parameter         RND       = 0,
    parameter         OVF       = 0
) (
    input  wire                   clk,
    input  wire                   rst,
    input  wire                   in_valid,
    input  wire [F_PRE:0]         pre,
    input  wire [10:0]            n,
    output reg                    out_valid,
    output reg  [I_OUT+F_OUT-1:0] out
);
    localparam W_PRE = F_PRE + 1;
    localparam W_C   = C_INT + C_FRAC;
    localparam W_P   = W_PRE + W_C;
    localparam W_Y   = C_INT + F_OUT + 2;   // pre <= 1, c < 2^C_INT, +1 carry of the rounding
    localparam W_O   = I_OUT + F_OUT;

    // ---- c(n) ----------------------------------------------------------------------------
    wire [W_C-1:0] c;
    generate
        if (COEF_KIND == 0) begin : g_linear
            localparam [W_C-1:0] A = COEF_A[W_C-1:0];
            localparam [W_C-1:0] B = COEF_B[W_C-1:0];
            // A*n + B in W_C+11 bits; it fits W_C bits by construction of the config.
            wire [W_C+10:0] c_full = {11'b0, A} * {{W_C{1'b0}}, n} + {11'b0, B};
            cs16_fit #(.W_IN(W_C + 11), .W_OUT(W_C)) u_fit (.i(c_full), .o(c));
        end else if (COEF_KIND == 1) begin : g_rom
            reg [W_C-1:0] rom [0:1008];
            initial $readmemh(COEF_ROM, rom);
            // 0 ..= 1008 for n in 16 ..= 1024; idx[10] is always 0 there (not needed)
            /* verilator lint_off UNUSEDSIGNAL */
            wire [10:0] idx = n - 11'd16;
            /* verilator lint_on UNUSEDSIGNAL */
            assign c = rom[idx[9:0]];
        end else begin : g_bad
            cs16_coef_error_COEF_KIND_must_be_0_or_1 u_bad ();
        end
    endgenerate

    // ---- y = round(pre * c) ----------------------------------------------------------------
    wire [W_P-1:0] p = {{W_C{1'b0}}, pre} * {{W_PRE{1'b0}}, c};
    wire [W_Y-1:0] y;
    cs16_round #(.W_IN(W_P), .FROM(F_PRE + C_FRAC), .TO(F_OUT), .MODE(RND), .W_OUT(W_Y))
        u_round (.p(p), .y(y));

    // ---- overflow into UQ(I_OUT).F_OUT -----------------------------------------------------
    wire [W_O-1:0] o_next;
    generate
        if (W_Y <= W_O) begin : g_fits
            cs16_fit #(.W_IN(W_Y), .W_OUT(W_O)) u_fit (.i(y), .o(o_next));
        end else begin : g_ovf
            if (OVF == 0) begin : g_sat
                wire over = |y[W_Y-1:W_O];
                assign o_next = over ? {W_O{1'b1}} : y[W_O-1:0];
            end else begin : g_wrap
                // wrap: the bits above I_OUT+F_OUT are dropped
                /* verilator lint_off UNUSEDSIGNAL */
                wire unused_hi = ^y[W_Y-1:W_O];
                /* verilator lint_on UNUSEDSIGNAL */
                assign o_next = y[W_O-1:0];
            end
        end
    endgenerate

    always @(posedge clk) begin
        if (rst) out_valid <= 1'b0;
        else     out_valid <= in_valid;
        if (in_valid) out <= o_next;
    end
endmodule
`default_nettype wire
