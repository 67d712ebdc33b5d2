// cs16_cgen.v -- the quantized coefficient c(n) of docs/datapath.md, LAT register stages
// from n to c (n is delayed first when the implementation needs fewer; at least 2, and at least
// the adder levels of the logic form). It depends on n only, so cs16_pipeline runs it in parallel with the lobe.
//
//   COEF_KIND 0, COEF_IMPL 0: c = A*n + B as a constant multiply-add in logic: A in
//       canonical signed digits (no two adjacent non-zero digits), one row of n (or ~n for a
//       digit -1) per digit, all constants folded into one (mod 2^W_C; c fits W_C bits by
//       construction of the config), summed by cs16_tree with a register after every level.
//   COEF_KIND 0, COEF_IMPL 1: the same c(n) as a ROM whose contents are computed at
//       elaboration; COEF_KIND 1: the ROM holds the file COEF_ROM (1009 hex words, line i =
//       c(16+i)). Synchronous read (a block RAM on FPGAs) plus one output register: LAT = 2.
// n must be 16 ..= 1024 (the ROM index is n - 16).
`timescale 1ns/1ps
`default_nettype none
module cs16_cgen #(
    parameter integer W_C       = 24,
    parameter integer COEF_KIND = 0,
    parameter integer COEF_IMPL = 0,
    parameter [127:0] COEF_A    = 128'd0,
    parameter [127:0] COEF_B    = 128'd0,
    parameter         COEF_ROM  = "coef_rom.hex",
    parameter integer LAT       = 3
) (
    input  wire           clk,
    input  wire [10:0]    n,
    output wire [W_C-1:0] c
);
    `include "cs16_func.vh"

    localparam [W_C-1:0] A = COEF_A[W_C-1:0];
    localparam [W_C-1:0] B = COEF_B[W_C-1:0];
    localparam ROM = (COEF_KIND != 0 || COEF_IMPL != 0) ? 1 : 0;

    // canonical signed digits of A, in one pass (constant functions that loop over the digits
    // again and again make elaboration slow): bit k of NZ is set for a non-zero digit at k,
    // bit k of NEG for a digit -1
    function [2*W_C-1:0] csd;        // {NEG, NZ}
        input integer dummy;
        reg [W_C+1:0] xv;
        integer i;
        begin
            xv = {2'b00, A};
            csd = {(2 * W_C){1'b0}};
            for (i = 0; i < W_C; i = i + 1) begin
                if (xv[0]) begin
                    csd[i] = 1'b1;
                    if (xv[1]) begin csd[W_C+i] = 1'b1; xv = xv + 1'b1; end
                    else       begin xv = xv - 1'b1; end
                end
                xv = xv >> 1;
            end
            if (dummy != 0) csd = {(2 * W_C){1'b0}};
        end
    endfunction
    localparam [2*W_C-1:0] CSD = csd(0);
    localparam [W_C-1:0]   NZ  = CSD[W_C-1:0];
    localparam [W_C-1:0]   NEG = CSD[2*W_C-1:W_C];
    // the folded constant: B + sum over digits -1 at k of (2^k - 2^(k+11)), mod 2^W_C
    // (-(n << k) = (~n << k) + 2^k - 2^(k+11) for the 11-bit n)
    function [W_C-1:0] kconst;
        input integer dummy;
        integer k;
        reg [W_C+12:0] v;
        begin
            v = {13'd0, B};
            for (k = 0; k < W_C; k = k + 1)
                if (NEG[k])
                    v = v + ({{(W_C + 12){1'b0}}, 1'b1} << k) - ({{(W_C + 12){1'b0}}, 1'b1} << (k + 11));
            kconst = v[W_C-1:0];
            if (dummy != 0) kconst = {W_C{1'b0}};
        end
    endfunction
    localparam [W_C-1:0] KC = kconst(0);

    // one row per non-zero digit (n << k or ~n << k), then the constant
    function integer ndig;
        input integer dummy;
        integer k;
        begin
            ndig = 0;
            for (k = 0; k < W_C; k = k + 1)
                if (NZ[k]) ndig = ndig + 1;
            ndig = ndig + 0 * dummy;
        end
    endfunction
    localparam ND   = ndig(0);
    function [8*ND+7:0] dpos;        // the digits' positions, 8 bits each
        input integer dummy;
        integer k, m;
        /* verilator lint_off UNUSEDSIGNAL */  // positions are < 256
        reg [31:0] v;
        /* verilator lint_on UNUSEDSIGNAL */
        begin
            dpos = {(8 * ND + 8){1'b0}};
            m = 0;
            for (k = 0; k < W_C; k = k + 1)
                if (NZ[k]) begin
                    v = k + dummy;
                    dpos[8*m +: 8] = v[7:0];
                    m = m + 1;
                end
        end
    endfunction
    function [ND:0] dneg;            // 1: the digit is -1
        input integer dummy;
        integer k, m;
        begin
            dneg = {(ND + 1){1'b0}};
            m = 0;
            for (k = 0; k < W_C; k = k + dummy + 1)
                if (NZ[k]) begin
                    dneg[m] = NEG[k];
                    m = m + 1;
                end
        end
    endfunction
    localparam HASK = (KC != {W_C{1'b0}} || ND == 0) ? 1 : 0;
    function [(ND+HASK)*W_C-1:0] masks;
        input integer dummy;
        integer k, m, cc;
        begin
            masks = {((ND + HASK) * W_C){1'b0}};
            m = 0;
            for (k = 0; k < W_C; k = k + 1)
                if (NZ[k]) begin
                    for (cc = k; cc < k + 11 && cc < W_C; cc = cc + 1)
                        masks[m*W_C + cc] = 1'b1;
                    m = m + 1;
                end
            if (HASK != 0) masks[ND*W_C +: W_C] = KC;
            if (dummy != 0) masks = {((ND + HASK) * W_C){1'b0}};
        end
    endfunction

    localparam H    = ND + HASK;
    localparam D    = cs16_clog2(H);
    localparam L_IN = ROM ? 2 : (D == 0) ? 1 : D;   // registers of the implementation

    wire [10:0] nd;
    cs16_delay #(.W(11), .N((LAT > L_IN) ? LAT - L_IN : 0)) u_dly (.clk(clk), .d(n), .q(nd));

    generate
        if (LAT < L_IN) begin : g_bad_lat
            cs16_cgen_error_LAT_too_small u_bad ();
        end
        if (COEF_KIND != 0 && COEF_KIND != 1) begin : g_bad
            cs16_cgen_error_COEF_KIND_must_be_0_or_1 u_bad ();
        end
        if (ROM) begin : g_rom
            reg [W_C-1:0] rom [0:1008];
            integer i;
            /* verilator lint_off UNUSEDSIGNAL */  // c fits W_C bits: the high half is 0
            reg [W_C+31:0]  rv;
            reg [31:0]      iv;
            /* verilator lint_on UNUSEDSIGNAL */
            initial begin
                if (COEF_KIND == 1) begin
                    $readmemh(COEF_ROM, rom);
                end else begin
                    for (i = 0; i < 1009; i = i + 1) begin
                        iv = i + 16;
                        rv = {32'd0, A} * {{W_C{1'b0}}, iv} + {32'd0, B};
                        rom[i] = rv[W_C-1:0];
                    end
                end
            end
            // n - 16 is 0 ..= 1008 for n in 16 ..= 1024; bit 10 is always 0 there
            /* verilator lint_off UNUSEDSIGNAL */
            wire [10:0] idx = nd - 11'd16;
            /* verilator lint_on UNUSEDSIGNAL */
            reg [W_C-1:0] rd, rq;
            always @(posedge clk) begin
                rd <= rom[idx[9:0]];
                rq <= rd;
            end
            assign c = rq;
        end else begin : g_logic
            // a register after every adder level (after the input bits if there is none)
            localparam [31:0] CUTS = (D == 0) ? 32'd1 : (((32'd1 << (D + 1)) - 32'd1) & ~32'd1);
            localparam [H*W_C-1:0] MS = masks(0);
            localparam [8*ND+7:0]  DP = dpos(0);    // digit positions, 8 bits each
            localparam [ND:0]      DN = dneg(0);    // 1: digit -1
            reg [H*W_C-1:0] bits, rows;
            /* verilator lint_off UNUSEDSIGNAL */  // n's bits shifted out above c
            reg [W_C+10:0]  sh;
            /* verilator lint_on UNUSEDSIGNAL */
            integer r;
            always @* begin
                for (r = 0; r < ND; r = r + 1)
                begin
                    sh = (DN[r] ? {{W_C{1'b0}}, ~nd} : {{W_C{1'b0}}, nd}) << DP[8*r +: 8];
                    rows[r*W_C +: W_C] = sh[W_C-1:0];
                end
                if (HASK != 0) rows[ND*W_C +: W_C] = KC;
                bits = rows;
            end
            cs16_tree #(.W(W_C), .H(H), .MASKS(MS), .CUTS(CUTS)) u_tree (
                .clk(clk), .bits(bits), .sum(c));
        end
    endgenerate
endmodule
`default_nettype wire
