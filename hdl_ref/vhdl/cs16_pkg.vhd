-- cs16_pkg.vhd -- arithmetic of the cs_16 datapath (docs/datapath.md) on ieee.fixed_pkg.
--
-- Every value is an unsigned ufixed(L downto -F): F fraction bits, the raw integer scaled by
-- 2^-F. A product of two ufixed carries all bits (fixed_pkg's sizing; `mul` computes it), so
-- the only lossy step is round_to, the datapath's rounding of a raw product to fewer
-- fraction bits:
--
--   round(p, from, to, mode), s = from - to, q = p >> s, r = p mod 2^s, h = 2^(s-1)
--     0 trunc     : q                                  fixed_pkg resize, fixed_truncate
--     1 ceil      : q + (r /= 0)                       written out below
--     2 half-up   : q + (r >= h)                       written out below
--     3 half-down : q + (r >  h)                       written out below
--     4 half-even : q + (r > h or (r = h and q odd))   fixed_pkg resize, fixed_round
--
-- fixed_round is round-to-nearest, ties to even (fixed_generic_pkg-body round_fixed: it
-- rounds up when the dropped part is above one half, or exactly one half and the kept LSB is
-- 1); fixed_pkg has no other rounding style, so ceil, half-up and half-down are built from
-- the kept bits q, the top dropped bit (r >= h) and the OR of the lower dropped bits.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use ieee.fixed_float_types.all;
use ieee.fixed_pkg.all;

package cs16_pkg is
    -- rounding codes of the RND_* generics
    constant RND_TRUNC     : natural := 0;
    constant RND_CEIL      : natural := 1;
    constant RND_HALF_UP   : natural := 2;
    constant RND_HALF_DOWN : natural := 3;
    constant RND_HALF_EVEN : natural := 4;
    -- overflow codes of OVF_OUT
    constant OVF_SATURATE  : natural := 0;
    constant OVF_WRAP      : natural := 1;

    -- round(p, -p'low, -right, mode) into ufixed(left downto right). Dropping no fraction
    -- bits (right <= p'low) is exact. Bits above `left` are dropped (wrap): the caller sizes
    -- `left` for the largest value that can occur.
    function round_to(p : ufixed; left, right : integer; mode : natural) return ufixed;

    -- The exact product a * b with the range fixed_pkg's "*" gives it,
    -- ufixed(a'high + b'high + 1 downto a'low + b'low), computed on 15-bit limbs with integer
    -- multiplies. The same bits as "*"; it is here for simulation speed only: GHDL's
    -- numeric_std multiply, which "*" calls, adds bit by bit; with "*" the datapath took
    -- 1.7 (8 bits) to 6.1 (48 bits) times the CPU time under GHDL (README.md).
    -- Synthesizes to a multiplier; tb_cs16_mul checks it against "*".
    function mul(a, b : ufixed) return ufixed;

    -- T_t(a) of docs/datapath.md ("Truncated squarers"): the square of a = UQ1.P (a < 1.0)
    -- summed from the folded partial-product matrix, only the bits of weight >= 2^(t-2P)
    -- kept. ufixed(0 downto -2P); t = 0 gives a*a exactly.
    function folded_square(a : ufixed; t : natural) return ufixed;

    -- A decimal string (the manifest's form of the wide constants COEF_A, COEF_B, COMP_SQk,
    -- any length) as an unsigned of `width` bits; fails (severity failure, naming `what`) on
    -- an empty string, a non-digit or a value >= 2^width.
    function parse_const(s : string; width : positive; what : string) return unsigned;

    -- The raw bits of a std_logic_vector as ufixed(left downto right) and back.
    function as_ufixed(v : std_logic_vector; left, right : integer) return ufixed;

    -- Width of the pipeline's `result` port: the format of the last stage that exists.
    function result_width(has_nl, has_coef, f_sq4, f_nl, i_out, f_out : natural)
        return positive;

    -- a when cond, else b (constant selection in declarations)
    function pick(cond : boolean; a, b : integer) return integer;
end package cs16_pkg;

package body cs16_pkg is
    function round_to(p : ufixed; left, right : integer; mode : natural) return ufixed is
        constant ULP    : ufixed(right downto right) := (others => '1');
        variable q      : ufixed(left downto right);
        variable r_top  : boolean;    -- r >= h: the highest dropped bit
        variable r_low  : boolean;    -- the dropped bits below it are not all 0
        variable inc    : boolean;
    begin
        assert mode <= RND_HALF_EVEN
            report "round_to: rounding code " & natural'image(mode) & " (allowed 0..4)"
            severity failure;
        if right <= p'low or mode = RND_TRUNC then
            return resize(p, left, right, fixed_wrap, fixed_truncate);
        elsif mode = RND_HALF_EVEN then
            return resize(p, left, right, fixed_wrap, fixed_round);
        end if;
        q     := resize(p, left, right, fixed_wrap, fixed_truncate);
        r_top := right - 1 <= p'high and p(right - 1) = '1';
        r_low := false;
        for i in p'low to minimum(right - 2, p'high) loop
            r_low := r_low or p(i) = '1';
        end loop;
        case mode is
            when RND_CEIL    => inc := r_top or r_low;    -- r /= 0
            when RND_HALF_UP => inc := r_top;             -- r >= h
            when others      => inc := r_top and r_low;   -- r >  h (half-down)
        end case;
        if inc then
            return resize(q + ULP, left, right, fixed_wrap, fixed_truncate);
        end if;
        return q;
    end function round_to;

    function mul(a, b : ufixed) return ufixed is
        constant LIMB  : positive := 15;        -- a limb product stays below 2^30
        constant BASE  : positive := 2 ** LIMB;
        constant NA    : positive := (a'length + LIMB - 1) / LIMB;
        constant NB    : positive := (b'length + LIMB - 1) / LIMB;
        type limbs_t is array (natural range <>) of natural;
        variable ua    : unsigned(NA * LIMB - 1 downto 0) := resize(unsigned(to_slv(a)), NA * LIMB);
        variable ub    : unsigned(NB * LIMB - 1 downto 0) := resize(unsigned(to_slv(b)), NB * LIMB);
        variable la    : limbs_t(0 to NA - 1);
        variable lb    : limbs_t(0 to NB - 1);
        variable prod  : unsigned((NA + NB) * LIMB - 1 downto 0);
        variable col   : natural;               -- the low parts of column k, plus carries
        variable carry : natural;               -- into column k + 1
        variable pp    : natural;
        variable res   : ufixed(a'high + b'high + 1 downto a'low + b'low);
    begin
        for i in la'range loop
            la(i) := to_integer(ua((i + 1) * LIMB - 1 downto i * LIMB));
        end loop;
        for j in lb'range loop
            lb(j) := to_integer(ub((j + 1) * LIMB - 1 downto j * LIMB));
        end loop;
        -- schoolbook: column k is the sum of la(i) * lb(k - i), each split at the limb
        carry := 0;
        for k in 0 to NA + NB - 1 loop
            col   := carry;
            carry := 0;
            for i in maximum(0, k - NB + 1) to minimum(k, NA - 1) loop
                pp    := la(i) * lb(k - i);
                col   := col + pp mod BASE;
                carry := carry + pp / BASE;
            end loop;
            prod((k + 1) * LIMB - 1 downto k * LIMB) := to_unsigned(col mod BASE, LIMB);
            carry := carry + col / BASE;
        end loop;
        res := to_ufixed(std_ulogic_vector(prod(res'length - 1 downto 0)), res'high, res'low);
        return res;
    end function mul;

    function folded_square(a : ufixed; t : natural) return ufixed is
        constant P   : natural := -a'low;
        -- the operand's fraction bits as a raw integer: abit(i) = a_i, weight 2^(i-P)
        variable abit : unsigned(P - 1 downto 0);
        -- raw integers in units of 2^-2P; a < 1.0, so the sum is below 2^2P
        variable acc : unsigned(2 * P downto 0) := (others => '0');
        variable row : unsigned(2 * P downto 0);
    begin
        abit := unsigned(to_slv(a(-1 downto -P)));
        -- row i of the folded matrix: a_i at column 2i, (a_i and a_j) at column i+j+1, j > i
        for i in 0 to P - 1 loop
            row := (others => '0');
            row(2 * i) := abit(i);
            for j in i + 1 to P - 1 loop
                row(i + j + 1) := abit(i) and abit(j);
            end loop;
            for col in 0 to 2 * P loop       -- the dropped columns
                if col < t then
                    row(col) := '0';
                end if;
            end loop;
            acc := acc + row;
        end loop;
        return to_ufixed(std_ulogic_vector(acc), 0, -2 * P);
    end function folded_square;

    function parse_const(s : string; width : positive; what : string) return unsigned is
        variable v : unsigned(width + 3 downto 0) := (others => '0');
        variable d : integer;
    begin
        assert s'length > 0 report what & ": empty string (a decimal number is expected)"
            severity failure;
        for i in s'range loop
            d := character'pos(s(i)) - character'pos('0');
            assert d >= 0 and d <= 9
                report what & "=""" & s & """: not a decimal number" severity failure;
            v := resize(v(width - 1 downto 0) * to_unsigned(10, 4), width + 4)
                 + to_unsigned(d, width + 4);
            assert v(width + 3 downto width) = 0
                report what & "=" & s & ": does not fit " & positive'image(width) & " bits"
                severity failure;
        end loop;
        return v(width - 1 downto 0);
    end function parse_const;

    function as_ufixed(v : std_logic_vector; left, right : integer) return ufixed is
    begin
        return to_ufixed(std_ulogic_vector(v), left, right);
    end function as_ufixed;

    function result_width(has_nl, has_coef, f_sq4, f_nl, i_out, f_out : natural)
        return positive is
    begin
        if has_coef /= 0 then
            return i_out + f_out;
        elsif has_nl /= 0 then
            return f_nl + 1;
        end if;
        return f_sq4 + 1;
    end function result_width;

    function pick(cond : boolean; a, b : integer) return integer is
    begin
        if cond then
            return a;
        end if;
        return b;
    end function pick;
end package body cs16_pkg;
