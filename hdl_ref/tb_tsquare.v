// tb_tsquare.v -- self-test of cs16_square against docs/datapath.md's definitions, written
// independently of the folded-matrix code: T_t(a) summed bit by bit over the diagonal and the
// pairs i < j, the "mean" compensation from its formula, and the rounding from q, r, h.
// Every operand 0 ..= 2^P (P = 9 and 12) goes through squarers for all five rounding modes,
// truncations t = 0, 1, an odd one and the largest allowed 2P-F, and compensations "mean"
// (0 for t = 0: the exact square) and the largest allowed 2^(P+1)-1, with 1 or 3 register
// stages (alternating).
// Ends with "<passed> passed, <failed> failed" ($fatal on failure). Icarus and Verilator.
`timescale 1ns/1ps
`default_nettype none
/* verilator lint_off BLKSEQ */
module tb_tsquare;
    reg clk = 1'b0;
    always #5 clk = ~clk;

    // T_t(a) + C by the definition (raw, 2P fraction bits)
    function [127:0] tdef;
        input [127:0] a;
        input integer p;
        input integer t;
        integer i, j;
        begin
            tdef = 128'd0;
            for (i = 0; i < p; i = i + 1)
                if (a[i] && 2 * i >= t) tdef = tdef + (128'd1 << (2 * i));
            for (i = 0; i < p; i = i + 1)
                for (j = i + 1; j < p; j = j + 1)
                    if (a[i] && a[j] && i + j + 1 >= t) tdef = tdef + (128'd1 << (i + j + 1));
        end
    endfunction
    // "mean": C = 2^t * floor((E4 + 2^(t+1)) / 2^(t+2)), capped at 2^(P+1)-1
    function [127:0] cmean;
        input integer p;
        input integer t;
        reg [127:0] e4;
        integer i, j;
        begin
            e4 = 128'd0;
            for (i = 0; i < p; i = i + 1)
                if (2 * i < t) e4 = e4 + (128'd1 << (2 * i + 1));
            for (i = 0; i < p; i = i + 1)
                for (j = i + 1; j < p; j = j + 1)
                    if (i + j + 1 < t) e4 = e4 + (128'd1 << (i + j + 1));
            cmean = ((e4 + (128'd1 << (t + 1))) >> (t + 2)) << t;
            if (cmean > (128'd1 << (p + 1)) - 128'd1) cmean = (128'd1 << (p + 1)) - 128'd1;
        end
    endfunction
    // round(v, from, to, mode), the table of docs/datapath.md
    function [127:0] rnd;
        input [127:0] v;
        input integer from;
        input integer to;
        input integer mode;
        reg [127:0] q, r, h;
        integer s;
        begin
            if (to >= from) rnd = v << (to - from);
            else begin
                s = from - to;
                q = v >> s;
                r = v & ((128'd1 << s) - 128'd1);
                h = 128'd1 << (s - 1);
                rnd = q;
                if (mode == 1 && r != 0) rnd = q + 1;
                if (mode == 2 && r >= h) rnd = q + 1;
                if (mode == 3 && r > h) rnd = q + 1;
                if (mode == 4 && (r > h || (r == h && q[0]))) rnd = q + 1;
            end
        end
    endfunction
    function [127:0] tsq;
        input [127:0] a;
        input integer p;
        input integer f;
        input integer t;
        input [127:0] c;
        input integer mode;
        begin
            if (a == (128'd1 << p)) tsq = 128'd1 << f;
            else tsq = rnd(tdef(a, p, t) + c, 2 * p, f, mode);
        end
    endfunction

    integer passed = 0, failed = 0;
    // operand sequence: 0 ..= 2^9 (checked by the P = 9 squarers), then 0 ..= 2^12 (P = 12)
    localparam N9 = (1 << 9) + 1, N12 = (1 << 12) + 1;
    integer    step = 0;
    /* verilator lint_off UNUSEDSIGNAL */
    reg [31:0] sa;
    /* verilator lint_on UNUSEDSIGNAL */
    reg [12:0] a = 13'd0;
    reg        ph9 = 1'b0, ph12 = 1'b0;    // a is an operand of the P = 9 / P = 12 squarers
    always @(posedge clk) begin
        step <= step + 1;
        ph9  <= step < N9;
        ph12 <= step >= N9 && step < N9 + N12;
        sa    = (step < N9) ? step : (step < N9 + N12) ? step - N9 : 0;
        a    <= sa[12:0];
        if (step == N9 + N12 + 8) begin
            $display("%0d passed, %0d failed", passed, failed);
            if (failed != 0 || passed != 5 * 4 * 2 * (N9 + N12))
                $fatal(1, "tb_tsquare: FAILED");
            $finish;
        end
    end

    // instances: size k (P, F), mode m, truncation index ti, compensation index ci, pipe pi
    localparam NSZ = 2;
    function integer psz; input integer k; psz = (k == 0) ? 9 : 12; endfunction
    function integer fsz; input integer k; fsz = (k == 0) ? 8 : 12; endfunction
    function integer tval;
        input integer k;
        input integer ti;
        begin
            case (ti)
                0: tval = 0;
                1: tval = 1;
                2: tval = 2 * psz(k) - fsz(k) - 3;         // odd for both sizes
                default: tval = 2 * psz(k) - fsz(k);       // the largest allowed
            endcase
        end
    endfunction
    function [127:0] cval;
        input integer k;
        input integer ti;
        input integer ci;
        begin
            case (ci)
                0: cval = (tval(k, ti) > 0) ? cmean(psz(k), tval(k, ti)) : 128'd0;
                default: cval = (128'd1 << (psz(k) + 1)) - 128'd1;
            endcase
        end
    endfunction

    genvar k, m, ti, ci, pi;
    generate
        for (k = 0; k < NSZ; k = k + 1) begin : g_k
            for (m = 0; m < 5; m = m + 1) begin : g_m
                for (ti = 0; ti < 4; ti = ti + 1) begin : g_t
                    for (ci = 0; ci < 2; ci = ci + 1) begin : g_c
                        for (pi = (m + ti + ci) % 2; pi < (m + ti + ci) % 2 + 1; pi = pi + 1) begin : g_p
                            localparam P  = psz(k);
                            localparam F  = fsz(k);
                            localparam T  = tval(k, ti);
                            localparam [127:0] C = cval(k, ti, ci);
                            localparam PIPE = (pi == 0) ? 1 : 3;
                            wire [F:0] y;
                            cs16_square #(.F_PREV(P), .F(F), .RND(m), .TRUNC(T), .COMP(C),
                                          .PIPE(PIPE)) u (.clk(clk), .s_in(a[P:0]), .s_out(y));
                            // the operand PIPE cycles ago, with its phase flag
                            reg [14*PIPE-1:0] hist;
                            wire [13:0] now = {(k == 0) ? ph9 : ph12, a};
                            if (PIPE == 1) begin : g_h1
                                always @(posedge clk) hist <= now;
                            end else begin : g_hn
                                always @(posedge clk) hist <= {hist[14*PIPE-15:0], now};
                            end
                            wire [13:0] old = hist[14*PIPE-1 -: 14];
                            reg [127:0] e;
                            always @(negedge clk) begin
                                if (old[13]) begin
                                    e = tsq({115'd0, old[12:0]}, P, F, T, C, m);
                                    if (e[F:0] == y && (e >> (F + 1)) == 0) passed = passed + 1;
                                    else begin
                                        failed = failed + 1;
                                        if (failed <= 10)
                                            $display("MISMATCH P=%0d F=%0d mode=%0d t=%0d C=%0d pipe=%0d a=%0d: %0d, expected %0d",
                                                     P, F, m, T, C, PIPE, old[12:0], y, e);
                                    end
                                end
                            end
                        end
                    end
                end
            end
        end
    endgenerate
endmodule
/* verilator lint_on BLKSEQ */
`default_nettype wire
