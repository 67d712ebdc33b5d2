// cs16_tree.v -- exact sum of H rows of W bits with a binary tree of ripple-carry adders (one
// carry chain per adder; maps onto iCE40/ECP5 carry chains), pipelined by CUTS.
//
// Row k is bits[k*W +: W]; MASKS[k*W +: W] marks the bits of row k that can be non-zero
// (the others must be 0). Level l (1 .. D, D = clog2(H)) adds rows pairwise: row j of level l
// is the sum of input rows j*2^l .. (j+1)*2^l - 1. Each adder spans only the columns where
// both operands can be non-zero (below that, the lower operand's bits pass through) up to the
// exact bit length of the group's largest possible value (the sum of its masks), so there is
// no wasted carry-out. The caller guarantees that the total is below 2^W (an adder is capped
// at bit W-1, which makes the sum exact mod 2^W).
//
// CUTS bit 0: register the input rows; bit l (1 .. D): register level l's result. Registers
// load every cycle (the data is qualified by the pipeline's valid chain). The latency is the
// number of set bits among CUTS[D:0].
`timescale 1ns/1ps
`default_nettype none
module cs16_tree #(
    parameter integer   W     = 8,
    parameter integer   H     = 1,
    parameter [H*W-1:0] MASKS = {(H * W){1'b1}},
    parameter [31:0]    CUTS  = 32'd0
) (
    input  wire           clk,
    input  wire [H*W-1:0] bits,
    output wire [W-1:0]   sum
);
    // index of the highest set bit of v (0 for v = 0), by binary search: constant functions
    // with long loops make elaboration slow
    function integer msb_of;
        input [W+63:0] v;
        integer b;
        begin
            msb_of = 0;
            for (b = 128; b > 0; b = b / 2)
                if (msb_of + b < W + 64 && (v >> (msb_of + b)) != 0) msb_of = msb_of + b;
        end
    endfunction

    // lowest column any of rows f .. f+s-1 can occupy (W if none)
    function integer grp_lsb;
        input integer f;
        input integer s;
        reg [W+63:0] o;
        integer k;
        begin
            o = {(W + 64){1'b0}};
            for (k = f; k < f + s && k < H; k = k + 1)
                o[W-1:0] = o[W-1:0] | MASKS[k*W +: W];
            if (o == 0) grp_lsb = W;
            else        grp_lsb = msb_of(o & (~o + 1'b1));   // the lowest set bit alone
        end
    endfunction

    // bit length - 1 of the largest value rows f .. f+s-1 can sum to (capped at W-1)
    function integer grp_msb;
        input integer f;
        input integer s;
        reg [W+63:0] mx;
        integer k;
        begin
            mx = {(W + 64){1'b0}};
            for (k = f; k < f + s && k < H; k = k + 1)
                mx = mx + {64'd0, MASKS[k*W +: W]};
            grp_msb = msb_of(mx);
            if (grp_msb > W - 1) grp_msb = W - 1;
        end
    endfunction

    function integer clog2;
        input integer v;
        integer r;
        begin
            r = 0;
            while ((1 << r) < v) r = r + 1;
            clog2 = r;
        end
    endfunction

    localparam D  = clog2(H);

    // One wire per row and level (g_lvl[l].g_row[j].q: after level l's cut); separate wires
    // instead of one wide vector keep event-driven simulators fast.
    genvar l, j;
    generate
        for (l = 0; l <= D; l = l + 1) begin : g_lvl
            localparam NR = (H + (1 << l) - 1) >> l;     // rows at this level
            for (j = 0; j < NR; j = j + 1) begin : g_row
                wire [W-1:0] d;   // before the cut
                wire [W-1:0] q;   // after it
                if (l == 0) begin : g_in
                    assign d = bits[j*W +: W];
                end else if ((2 * j + 1) * (1 << (l - 1)) >= H) begin : g_pass
                    assign d = g_lvl[l-1].g_row[2*j].q;
                end else begin : g_add
                    localparam FA = 2 * j * (1 << (l - 1));  // first level-0 row of operand A
                    localparam FB = FA + (1 << (l - 1));     // ... of operand B
                    localparam LA = grp_lsb(FA, 1 << (l - 1));
                    localparam LB = grp_lsb(FB, 1 << (l - 1));
                    localparam L  = (LA < LB) ? LA : LB;
                    localparam U  = (LA < LB) ? LB : LA;
                    localparam M  = grp_msb(FA, 1 << l);
                    /* verilator lint_off UNUSEDSIGNAL */  // bits outside the adder's span are 0
                    wire [W-1:0] a = g_lvl[l-1].g_row[2*j].q;
                    wire [W-1:0] b = g_lvl[l-1].g_row[2*j+1].q;
                    /* verilator lint_on UNUSEDSIGNAL */
                    if (U > L) begin : g_low
                        // only the operand with the lower first column has bits here
                        assign d[U-1:L] = (LA < LB) ? a[U-1:L] : b[U-1:L];
                    end
                    if (L > 0) begin : g_zero_lo
                        assign d[L-1:0] = {L{1'b0}};
                    end
                    assign d[M:U] = a[M:U] + b[M:U];
                    if (M < W - 1) begin : g_zero_hi
                        assign d[W-1:M+1] = {(W-1-M){1'b0}};
                    end
                end
                if (CUTS[l]) begin : g_reg
                    reg [W-1:0] r;
                    always @(posedge clk) r <= d;
                    assign q = r;
                end else begin : g_wire
                    assign q = d;
                end
            end
        end
    endgenerate

    assign sum = g_lvl[D].g_row[0].q;

    // clk is unused when CUTS selects no register
    /* verilator lint_off UNUSEDSIGNAL */
    wire unused_clk = clk;
    /* verilator lint_on UNUSEDSIGNAL */
endmodule
`default_nettype wire
