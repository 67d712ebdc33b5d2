// cs16_rpost.v -- the rounding step after an exact sum that already holds the rounding
// constant (cs16_rconst), combinational.
//
//   S >= 1 : y = p >> S, and for MODE 4 (half-even) y[0] is cleared when p[S-1:0] == 0
//            (p = v + 2^(S-1): the low bits are 0 exactly on a tie, and clearing the LSB of
//            q + 1 then gives the even neighbour; docs/datapath.md's five modes follow from
//            the constant: trunc 0, ceil 2^S-1, half-up 2^(S-1), half-down 2^(S-1)-1)
//   S <= 0 : y = p << -S (exact)
// The result is zero-extended or truncated to W_OUT bits (callers size it to what can occur).
`timescale 1ns/1ps
`default_nettype none
module cs16_rpost #(
    parameter integer W     = 16,
    parameter integer S     = 0,
    parameter integer MODE  = 0,
    parameter integer W_OUT = 16
) (
    /* verilator lint_off UNUSEDSIGNAL */  // the dropped low bits matter only for half-even
    input  wire [W-1:0]     p,
    /* verilator lint_on UNUSEDSIGNAL */
    output wire [W_OUT-1:0] y
);
    generate
        if (MODE < 0 || MODE > 4) begin : g_bad_mode
            cs16_rpost_error_MODE_must_be_0_to_4 u_bad ();
        end
        if (S <= 0) begin : g_shift
            localparam L = -S;
            wire [W+L-1:0] sh;
            if (L == 0) begin : g_nosh
                assign sh = p;
            end else begin : g_sh
                assign sh = {p, {L{1'b0}}};
            end
            cs16_fit #(.W_IN(W + L), .W_OUT(W_OUT)) u_fit (.i(sh), .o(y));
        end else begin : g_round
            if (W - S < 1) begin : g_bad
                cs16_rpost_error_W_must_exceed_S u_bad ();
            end
            wire [W-S-1:0] q = p[W-1:S];
            wire [W-S-1:0] r;
            if (MODE == 4) begin : g_even
                wire tie = ~|p[S-1:0];
                if (W - S > 1) begin : g_wide
                    assign r = {q[W-S-1:1], q[0] & ~tie};
                end else begin : g_narrow
                    assign r = q & ~tie;
                end
            end else begin : g_plain
                assign r = q;
            end
            cs16_fit #(.W_IN(W - S), .W_OUT(W_OUT)) u_fit (.i(r), .o(y));
        end
    endgenerate
endmodule
`default_nettype wire
