// tb_cs16.v -- self-checking testbench for cs16_pipeline (Icarus Verilog and Verilator).
//
// Vector file: one vector per line, plain hex ($readmemh), HEX_W = 4*ceil(VEC_W/4) bits,
// fields packed MSB first. Default layout (LSB positions, all overridable):
//   [ x : F_IN+1 ][ n : 11 ][ nl : F_NLIN+1, only if HAS_NL ][ lobe : F_SQ4+1 ][ out : W_OUT ]
//   MSB                                                                                  LSB
// W_OUT = I_OUT+F_OUT if HAS_COEF, else F_NL+1 if HAS_NL, else F_SQ4+1.
//
// Plusargs: +vectors=FILE (default parameter VECTORS), +count=N (default COUNT, must be
// 1 ..= MAX_COUNT), +seed=S (idle-cycle pattern), +idle=P (percent of idle input cycles,
// default 25).
//
// The memory is filled with a poison word (all ones, which can never be a legal vector: the
// x field would exceed 2^F_IN) before $readmemh; every one of the `count` entries must then be
// loaded (not poison, no X/Z bits, x/n/nl in range, padding bits zero). Under Verilator (which
// is 2-state and reads X digits as 0) the file is additionally scanned for non-hex characters.
// Any load problem, an X in an expected value, a mismatch, or a number of outputs != count
// is a failure. The last line printed by the testbench is always
//   "<passed> passed, <failed> failed"
// and on failure it is followed by $fatal (non-zero exit status).
`timescale 1ns/1ps
`default_nettype none
// Testbench bookkeeping (counters, expected values) uses blocking assignments in clocked
// processes on purpose; none of these variables feeds the DUT.
/* verilator lint_off BLKSEQ */
module tb_cs16;
    // ---- DUT configuration (see cs16_pipeline.v) -------------------------------------------
    parameter         F_IN      = 16;
    parameter         F_MUL     = 16;
    parameter         RND_MUL   = 0;
    parameter         F_SQ1     = 16;
    parameter         RND_SQ1   = 0;
    parameter         F_SQ2     = 16;
    parameter         RND_SQ2   = 0;
    parameter         F_SQ3     = 16;
    parameter         RND_SQ3   = 0;
    parameter         F_SQ4     = 16;
    parameter         RND_SQ4   = 0;
    parameter         TRUNC_SQ1 = 0;
    parameter         TRUNC_SQ2 = 0;
    parameter         TRUNC_SQ3 = 0;
    parameter         TRUNC_SQ4 = 0;
    parameter [127:0] COMP_SQ1  = 128'd0;
    parameter [127:0] COMP_SQ2  = 128'd0;
    parameter [127:0] COMP_SQ3  = 128'd0;
    parameter [127:0] COMP_SQ4  = 128'd0;
    parameter         HAS_NL    = 0;
    parameter         F_NLIN    = 16;
    parameter         F_NL      = 16;
    parameter         RND_NL    = 0;
    parameter         HAS_COEF  = 0;
    parameter         C_FRAC    = 16;
    parameter         C_INT     = 8;
    parameter         COEF_KIND = 0;
    parameter [127:0] COEF_A    = 128'd0;
    parameter [127:0] COEF_B    = 128'd0;
    parameter         COEF_ROM  = "coef_rom.hex";
    parameter         COEF_IMPL = 0;
    parameter         F_OUT     = 16;
    parameter         I_OUT     = 8;
    parameter         RND_OUT   = 0;
    parameter         OVF_OUT   = 0;
    parameter         PIPE_MUL  = 1;
    parameter         PIPE_SQ   = 1;
    parameter         PIPE_NL   = 1;
    parameter         PIPE_COEF = 1;
    parameter         ARITH     = 1;

    `include "cs16_func.vh"

    // ---- vector file -----------------------------------------------------------------------
    parameter         VECTORS   = "vectors.hex";
    parameter         COUNT     = 1000;       // default number of vectors (+count=N)
    parameter         MAX_COUNT = 1000;       // depth of the vector memory

    localparam W_X    = F_IN + 1;
    localparam W_N    = 11;
    // W_NL only feeds the default of N_LSB: unused when the layout is overridden (glint's
    // manifests pass every *_LSB explicitly).
    /* verilator lint_off UNUSEDPARAM */
    localparam W_NL   = (HAS_NL != 0) ? (F_NLIN + 1) : 0;
    /* verilator lint_on UNUSEDPARAM */
    localparam W_LOBE = F_SQ4 + 1;
    localparam W_OUT  = (HAS_COEF != 0) ? (I_OUT + F_OUT) :
                        (HAS_NL   != 0) ? (F_NL + 1) : (F_SQ4 + 1);
    // the pipeline's latency (the same function sets cs16_pipeline.LATENCY); every output
    // must arrive exactly this many cycles after its input
    localparam LATENCY = cs16_latency(PIPE_MUL, PIPE_SQ, HAS_NL, PIPE_NL, HAS_COEF, PIPE_COEF);

    parameter OUT_LSB  = 0;
    parameter LOBE_LSB = OUT_LSB + W_OUT;
    parameter NL_LSB   = LOBE_LSB + W_LOBE;
    parameter N_LSB    = NL_LSB + W_NL;
    parameter X_LSB    = N_LSB + W_N;
    parameter VEC_W    = X_LSB + W_X;

    localparam HEX_W = 4 * ((VEC_W + 3) / 4);
    localparam [HEX_W-1:0] POISON = {HEX_W{1'b1}};

    // ---- clock, DUT ------------------------------------------------------------------------
    reg clk = 1'b0;
    always #5 clk = ~clk;

    // reset: held until the vectors are loaded and checked (start), then 3 more cycles
    reg              rst = 1'b1;
    reg              start = 1'b0;
    reg  [1:0]       rst_cnt = 2'd0;
    always @(posedge clk) begin
        if (start && rst_cnt != 2'd3) rst_cnt <= rst_cnt + 2'd1;
        rst <= !(start && rst_cnt == 2'd3);
    end

    reg              in_valid;
    reg  [F_IN:0]    x_in;
    reg  [10:0]      n_in;
    reg  [F_NLIN:0]  nl_in;
    wire             out_valid;
    wire [F_SQ4:0]   lobe;
    wire [W_OUT-1:0] out;

    cs16_pipeline #(
        .F_IN(F_IN), .F_MUL(F_MUL), .RND_MUL(RND_MUL),
        .F_SQ1(F_SQ1), .RND_SQ1(RND_SQ1), .F_SQ2(F_SQ2), .RND_SQ2(RND_SQ2),
        .F_SQ3(F_SQ3), .RND_SQ3(RND_SQ3), .F_SQ4(F_SQ4), .RND_SQ4(RND_SQ4),
        .TRUNC_SQ1(TRUNC_SQ1), .TRUNC_SQ2(TRUNC_SQ2), .TRUNC_SQ3(TRUNC_SQ3),
        .TRUNC_SQ4(TRUNC_SQ4), .COMP_SQ1(COMP_SQ1), .COMP_SQ2(COMP_SQ2), .COMP_SQ3(COMP_SQ3),
        .COMP_SQ4(COMP_SQ4),
        .HAS_NL(HAS_NL), .F_NLIN(F_NLIN), .F_NL(F_NL), .RND_NL(RND_NL),
        .HAS_COEF(HAS_COEF), .C_FRAC(C_FRAC), .C_INT(C_INT), .COEF_KIND(COEF_KIND),
        .COEF_A(COEF_A), .COEF_B(COEF_B), .COEF_ROM(COEF_ROM), .COEF_IMPL(COEF_IMPL),
        .F_OUT(F_OUT), .I_OUT(I_OUT), .RND_OUT(RND_OUT), .OVF_OUT(OVF_OUT),
        .PIPE_MUL(PIPE_MUL), .PIPE_SQ(PIPE_SQ), .PIPE_NL(PIPE_NL), .PIPE_COEF(PIPE_COEF),
        .ARITH(ARITH)
    ) dut (
        .clk(clk), .rst(rst), .in_valid(in_valid), .x(x_in), .n(n_in), .nl(nl_in),
        .out_valid(out_valid), .lobe(lobe), .out(out));

    // ---- vectors ---------------------------------------------------------------------------
    reg [HEX_W-1:0] mem [0:MAX_COUNT-1];
    integer         sent_at [0:MAX_COUNT-1];   // tcyc when vector i was presented
    integer         tcyc = 0;                  // cycle counter (nonblocking: no races)
    always @(posedge clk) tcyc <= tcyc + 1;
    reg [8*1024-1:0] vec_file;
    integer count, seed, idle_pct;
    integer i, fd, ch, bad, lines, in_line, in_comment, prev_slash;
    integer passed, failed, received, sent, cycles;
    reg     done_sending;
    reg     load_ok;

    // field extraction; each function reads only its own field of the word
    /* verilator lint_off UNUSEDSIGNAL */
    function [W_X-1:0] f_x;      input [HEX_W-1:0] v; f_x    = v[X_LSB +: W_X];       endfunction
    function [W_N-1:0] f_n;      input [HEX_W-1:0] v; f_n    = v[N_LSB +: W_N];       endfunction
    function [W_LOBE-1:0] f_lobe; input [HEX_W-1:0] v; f_lobe = v[LOBE_LSB +: W_LOBE]; endfunction
    function [W_OUT-1:0] f_out;  input [HEX_W-1:0] v; f_out  = v[OUT_LSB +: W_OUT];   endfunction
    function [F_NLIN:0] f_nl;
        input [HEX_W-1:0] v;
        begin
            f_nl = {(F_NLIN + 1){1'b0}};
            if (HAS_NL != 0) f_nl = v[NL_LSB +: F_NLIN + 1];
        end
    endfunction
    /* verilator lint_on UNUSEDSIGNAL */
    // padding bits above VEC_W must be zero
    function pad_ok;
        input [HEX_W-1:0] v;
        integer k;
        begin
            pad_ok = 1'b1;
            for (k = VEC_W; k < HEX_W; k = k + 1)
                if (v[k] !== 1'b0) pad_ok = 1'b0;
        end
    endfunction

    task finish_run;
        begin
            $display("%0d passed, %0d failed", passed, failed);
            if (failed != 0 || passed == 0)
                $fatal(1, "tb_cs16: FAILED");
            $finish;
        end
    endtask

    task load_fail;
        input [8*80-1:0] why;
        begin
            $display("ERROR: %0s", why);
            passed = 0;
            failed = (count > 0) ? count : 1;
            load_ok = 1'b0;
            finish_run;
        end
    endtask

    initial begin
        in_valid = 1'b0; x_in = 0; n_in = 0; nl_in = 0;
        passed = 0; failed = 0; received = 0; sent = 0; done_sending = 1'b0; cycles = 0;

        /* verilator lint_off WIDTH */  // string parameter into a wide string register
        if (!$value$plusargs("vectors=%s", vec_file)) vec_file = VECTORS;
        /* verilator lint_on WIDTH */
        if (!$value$plusargs("count=%d", count))      count = COUNT;
        if (!$value$plusargs("seed=%d", seed))        seed = 1;
        if (!$value$plusargs("idle=%d", idle_pct))    idle_pct = 25;

        $display("tb_cs16: vectors=%0s count=%0d seed=%0d idle=%0d%% VEC_W=%0d latency=%0d",
                 vec_file, count, seed, idle_pct, VEC_W, LATENCY);
        load_ok = 1'b1;
        if (count < 1 || count > MAX_COUNT) begin
            $display("ERROR: count=%0d outside 1..MAX_COUNT=%0d", count, MAX_COUNT);
            load_fail("bad vector count");
        end

        // ---- load with poison, then verify every entry ----
        for (i = 0; i < MAX_COUNT; i = i + 1) mem[i] = POISON;
        fd = 0;
        if (load_ok) begin
            fd = $fopen(vec_file, "r");
            if (fd == 0) load_fail("cannot open the vector file");
        end
`ifdef VERILATOR
        // 2-state simulation: X/Z digits would silently read as 0. Scan the text.
        if (load_ok) begin
            bad = 0; lines = 0; in_line = 0; in_comment = 0; prev_slash = 0;
            ch = $fgetc(fd);
            while (ch != -1) begin
                if (ch == 10) begin
                    if (in_line != 0) lines = lines + 1;
                    in_line = 0; in_comment = 0; prev_slash = 0;
                end else if (in_comment != 0) begin
                    // skip the rest of a // comment
                end else if (ch == "/") begin
                    if (prev_slash != 0) in_comment = 1;
                    prev_slash = 1;
                end else if ((ch >= "0" && ch <= "9") || (ch >= "a" && ch <= "f") ||
                             (ch >= "A" && ch <= "F")) begin
                    in_line = 1; prev_slash = 0;
                end else if (ch == " " || ch == 9 || ch == 13) begin
                    prev_slash = 0;
                end else begin
                    if (bad < 10)
                        $display("ERROR: vector file line %0d: illegal character '%c'",
                                 lines + 1, ch[7:0]);
                    bad = bad + 1; prev_slash = 0;
                end
                ch = $fgetc(fd);
            end
            if (bad != 0) load_fail("vector file contains non-hex characters (X/Z?)");
        end
`endif
        if (fd != 0) $fclose(fd);
        if (load_ok) begin
            $readmemh(vec_file, mem, 0, count - 1);
            bad = 0;
            for (i = 0; i < count; i = i + 1) begin
                if (mem[i] === POISON || (^mem[i]) === 1'bx || !pad_ok(mem[i]) ||
                    f_x(mem[i]) > (1 << F_IN) || f_n(mem[i]) < 16 || f_n(mem[i]) > 1024 ||
                    f_nl(mem[i]) > (1 << F_NLIN)) begin
                    if (bad < 10)
                        $display("ERROR: vector %0d not loaded or illegal: %h%0s", i + 1, mem[i],
                                 (mem[i] === POISON) ? " (poison: file too short?)" : "");
                    bad = bad + 1;
                end
            end
            if (bad != 0) begin
                $display("ERROR: %0d of %0d vectors missing, X or out of range", bad, count);
                load_fail("vector file unusable");
            end
        end

        // ---- run ----
        if (load_ok) start = 1'b1;
    end

    // driver: present vector `sent` with random idle cycles in between
    always @(posedge clk) begin
        if (rst) begin
            in_valid <= 1'b0;
        end else if (sent < count) begin
            if (($random(seed) & 32'h7fffffff) % 100 < idle_pct) begin
                in_valid <= 1'b0;
                x_in <= {(F_IN + 1){1'bx}}; n_in <= {11{1'bx}}; nl_in <= {(F_NLIN + 1){1'bx}};
            end else begin
                in_valid <= 1'b1;
                x_in  <= f_x(mem[sent]);
                n_in  <= f_n(mem[sent]);
                nl_in <= f_nl(mem[sent]);
                sent_at[sent] = tcyc;
                sent  <= sent + 1;
            end
        end else begin
            in_valid <= 1'b0;
            done_sending <= 1'b1;
        end
    end

    // checker: outputs come back in order
    reg [W_LOBE-1:0] e_lobe;
    reg [W_OUT-1:0]  e_out;
    always @(posedge clk) begin
        if (!rst && out_valid === 1'b1) begin
            if (received >= count) begin
                failed = failed + 1;
                if (failed <= 10) $display("MISMATCH: extra output #%0d", received);
            end else begin
                e_lobe = f_lobe(mem[received]);
                e_out  = f_out(mem[received]);
                // presented at sent_at, registered at the next edge, out_valid after LATENCY
                // more edges, seen here one edge later
                if (tcyc - sent_at[received] != LATENCY + 1) begin
                    failed = failed + 1;
                    if (failed <= 10)
                        $display("MISMATCH: vector %0d came out %0d cycles after its input, LATENCY is %0d",
                                 received + 1, tcyc - sent_at[received] - 1, LATENCY);
                end else if ((^e_lobe) === 1'bx || (^e_out) === 1'bx || lobe !== e_lobe || out !== e_out) begin
                    failed = failed + 1;
                    if (failed <= 10)
                        $display("MISMATCH: vector %0d: x=%h n=%0d nl=%h => lobe=%h expected %h, out=%h expected %h",
                                 received + 1, f_x(mem[received]), f_n(mem[received]),
                                 f_nl(mem[received]), lobe, e_lobe, out, e_out);
                end else begin
                    passed = passed + 1;
                end
            end
            received = received + 1;
        end else if (!rst && out_valid !== 1'b0) begin
            failed = failed + 1;
            if (failed <= 10) $display("MISMATCH: out_valid is %b", out_valid);
        end
    end

    // end of run: drain the pipeline, then check the number of outputs
    always @(posedge clk) begin
        if (!rst) cycles = cycles + 1;
        if (done_sending) begin
            repeat (LATENCY + 8) @(posedge clk);
            if (received != count) begin
                $display("ERROR: received %0d outputs for %0d vectors", received, count);
                if (received < count) failed = failed + (count - received);
            end
            finish_run;
        end
    end
endmodule
/* verilator lint_on BLKSEQ */
`default_nettype wire
