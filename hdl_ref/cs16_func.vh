// cs16_func.vh -- constant functions shared by the reference RTL (included inside modules).

// ceil(log2(v)), 0 for v <= 1
function integer cs16_clog2;
    input integer v;
    integer r;
    begin
        r = 0;
        while ((1 << r) < v) r = r + 1;
        cs16_clog2 = r;
    end
endfunction

// The rounding constant of docs/datapath.md's branch-free form for a shift by s >= 1:
// trunc 0, ceil 2^s-1, half-up 2^(s-1), half-down 2^(s-1)-1, half-even 2^(s-1) (half-even
// then clears the result's LSB on a tie, see cs16_rpost). 0 for s <= 0 (exact shift).
function [127:0] cs16_rconst;
    input integer s;
    input integer mode;
    begin
        cs16_rconst = 128'd0;
        if (s > 0) begin
            if (mode == 1)      cs16_rconst = (128'd1 << s) - 128'd1;
            else if (mode == 2) cs16_rconst = 128'd1 << (s - 1);
            else if (mode == 3) cs16_rconst = (128'd1 << (s - 1)) - 128'd1;
            else if (mode == 4) cs16_rconst = 128'd1 << (s - 1);
        end
    end
endfunction

// Register placement of a block of nseg combinational segments with pipe >= 1 registers.
// Bit p of the result: a register after segment p (bit 0: before segment 1, i.e. right after
// the partial products are formed; bit nseg: the block's output register, always set).
// The pipe-1 other registers go to the boundaries between segments, spread evenly; once
// every boundary has one, the next goes to bit 0. Registers beyond nseg+1 are not placed
// here (see cs16_extra: they delay the block's output).
function [31:0] cs16_cutmask;
    input integer nseg;
    input integer pipe;
    integer nn, k, p;
    reg [31:0] m;
    begin
        m = 32'd0;
        m[nseg] = 1'b1;
        nn = pipe - 1;
        if (nn > nseg - 1) nn = nseg - 1;
        if (nn < 0) nn = 0;
        for (k = 1; k <= nn; k = k + 1) begin
            p = (2 * k * nseg + nn + 1) / (2 * (nn + 1));   // round(k*nseg/(n+1))
            if (p < 1) p = 1;
            while (m[p] && p < nseg - 1) p = p + 1;
            while (m[p] && p > 1) p = p - 1;
            m[p] = 1'b1;
        end
        if (pipe - 1 > nseg - 1 && nseg > 0) m[0] = 1'b1;
        cs16_cutmask = m;
    end
endfunction

// registers of a block beyond what cs16_cutmask places (pure output delay)
function integer cs16_extra;
    input integer nseg;
    input integer pipe;
    begin
        cs16_extra = (pipe > nseg + 1) ? pipe - nseg - 1 : 0;
    end
endfunction

// number of set bits in m[hi:0]
function integer cs16_popcount;
    input [31:0] m;
    input integer hi;
    integer k;
    begin
        cs16_popcount = 0;
        for (k = 0; k <= hi; k = k + 1)
            if (m[k]) cs16_popcount = cs16_popcount + 1;
    end
endfunction

// Cycles from an input accepted with in_valid to its out_valid (cs16_pipeline.LATENCY):
// 1 input register + PIPE_MUL (sub, mul, clamp) + 4*PIPE_SQ + [PIPE_NL] + [PIPE_COEF].
function integer cs16_latency;
    input integer pipe_mul;
    input integer pipe_sq;
    input integer has_nl;
    input integer pipe_nl;
    input integer has_coef;
    input integer pipe_coef;
    begin
        cs16_latency = 1 + pipe_mul + 4 * pipe_sq + ((has_nl != 0) ? pipe_nl : 0) +
                       ((has_coef != 0) ? pipe_coef : 0);
    end
endfunction
