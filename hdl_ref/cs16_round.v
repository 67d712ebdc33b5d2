// cs16_round.v -- the shared rounding step of docs/datapath.md (combinational).
//
// round(p, FROM, TO, MODE): p is an unsigned raw value with FROM fraction bits, the result
// has TO fraction bits.
//   TO >= FROM : exact, p << (TO - FROM)
//   TO <  FROM : s = FROM - TO, q = p >> s, r = p mod 2^s, h = 2^(s-1), result q + inc with
//     MODE 0 trunc     : inc = 0
//     MODE 1 ceil      : inc = (r != 0)
//     MODE 2 half-up   : inc = (r >= h)
//     MODE 3 half-down : inc = (r >  h)
//     MODE 4 half-even : inc = (r >  h) | (r == h & q[0])
// With r_top = r[s-1] and r_low = (r[s-2:0] != 0): r != 0 <=> r_top|r_low,
// r >= h <=> r_top, r > h <=> r_top & r_low, r == h <=> r_top & ~r_low.
//
// The full-precision result has W_IN - s + 1 bits (one carry bit) or W_IN + (TO - FROM) bits;
// it is zero-extended or truncated to W_OUT. The caller picks W_OUT wide enough for the
// values that can occur (truncation = wrap, used deliberately only by OVF wrap).
`timescale 1ns/1ps
`default_nettype none
module cs16_round #(
    parameter W_IN  = 16,  // width of p
    parameter FROM  = 8,   // fraction bits of p
    parameter TO    = 4,   // fraction bits of the result
    parameter MODE  = 0,   // 0 trunc, 1 ceil, 2 half-up, 3 half-down, 4 half-even
    parameter W_OUT = 16   // width of the result bus
) (
    input  wire [W_IN-1:0]  p,
    output wire [W_OUT-1:0] y
);
    generate
        if (TO >= FROM) begin : g_exact
            localparam L    = TO - FROM;
            localparam W_SH = W_IN + L;
            wire [W_SH-1:0] p_sh;
            if (L == 0) begin : g_noshift
                assign p_sh = p;
            end else begin : g_shift
                assign p_sh = {p, {L{1'b0}}};
            end
            cs16_fit #(.W_IN(W_SH), .W_OUT(W_OUT)) u_fit (.i(p_sh), .o(y));
        end else begin : g_round
            localparam S   = FROM - TO;
            localparam W_Q = W_IN - S;
            if (W_Q < 1) begin : g_bad
                // Elaboration error on purpose: the input must keep at least one integer bit.
                cs16_round_error_W_IN_must_exceed_FROM_minus_TO u_bad ();
            end
            if (MODE < 0 || MODE > 4) begin : g_bad_mode
                cs16_round_error_MODE_must_be_0_to_4 u_bad ();
            end
            wire [W_Q-1:0] q     = p[W_IN-1:S];
            wire           r_top = p[S-1];
            wire           r_low;
            if (S > 1) begin : g_low
                assign r_low = |p[S-2:0];
            end else begin : g_nolow
                assign r_low = 1'b0;
            end
            wire inc = (MODE == 1) ? (r_top | r_low) :
                       (MODE == 2) ? r_top :
                       (MODE == 3) ? (r_top & r_low) :
                       (MODE == 4) ? (r_top & (r_low | q[0])) :
                                     1'b0;
            wire [W_Q:0] sum = {1'b0, q} + {{W_Q{1'b0}}, inc};
            cs16_fit #(.W_IN(W_Q + 1), .W_OUT(W_OUT)) u_fit (.i(sum), .o(y));
        end
    endgenerate
endmodule
`default_nettype wire
