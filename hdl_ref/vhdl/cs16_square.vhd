-- cs16_square.vhd -- one squaring stage sq_k of docs/datapath.md, one register stage.
--
--   exact (TRUNC = 0, COMP = "0"):  s_k = round(s_{k-1}^2, 2P, F, RND)
--   truncated (otherwise):          s_k = 1.0                               if s_{k-1} = 1.0
--                                       = round(T_t(s_{k-1}) + C, 2P, F, RND) otherwise
--
-- with P = F_PREV, t = TRUNC (the lowest t columns of the folded partial-product matrix are
-- dropped, 0 <= t <= 2P - F) and C = COMP, the compensation constant in units of 2^-2P
-- (a decimal string, 0 <= C <= 2^(P+1) - 1). UQ1.P -> UQ1.F; the value never exceeds 1.0.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use ieee.fixed_float_types.all;
use ieee.fixed_pkg.all;
use work.cs16_pkg.all;

entity cs16_square is
    generic (
        F_PREV : positive := 16;       -- P: fraction bits of the operand
        F      : positive := 16;       -- fraction bits of the result
        RND    : natural  := 0;        -- rounding code 0..4
        TRUNC  : natural  := 0;        -- t: dropped columns of the folded square
        COMP   : string   := "0"       -- C: compensation, raw units of 2^-2P
    );
    port (
        clk       : in  std_logic;
        rst       : in  std_logic;     -- synchronous, active high; clears out_valid
        in_valid  : in  std_logic;
        s_in      : in  ufixed(0 downto -F_PREV);
        out_valid : out std_logic;
        s_out     : out ufixed(0 downto -F)
    );
end entity cs16_square;

architecture rtl of cs16_square is
    constant P      : positive := F_PREV;
    constant C_RAW  : unsigned(P downto 0) := parse_const(COMP, P + 1, "COMP (compensation)");
    constant C      : ufixed(0 downto -2 * P) :=
        to_ufixed(std_ulogic_vector(resize(C_RAW, 2 * P + 1)), 0, -2 * P);
    constant EXACT  : boolean := TRUNC = 0 and C_RAW = 0;
    constant ONE    : ufixed(0 downto -F) := (0 => '1', others => '0');
begin
    assert RND <= RND_HALF_EVEN
        report "cs16_square: RND=" & natural'image(RND) & " (allowed 0..4)" severity failure;
    assert TRUNC = 0 or TRUNC <= 2 * P - F
        report "cs16_square: TRUNC=" & natural'image(TRUNC) & " with F_PREV=" &
               positive'image(P) & ", F=" & positive'image(F) &
               " (allowed 0 ..= 2*F_PREV - F: only columns the rounding drops)"
        severity failure;

    process (clk)
        variable sq : ufixed(1 downto -2 * P);
    begin
        if rising_edge(clk) then
            if rst = '1' then
                out_valid <= '0';
            else
                out_valid <= in_valid;
            end if;
            if in_valid = '1' then
                if EXACT then
                    sq    := mul(s_in, s_in);
                    s_out <= round_to(sq, 0, -F, RND);
                elsif s_in(0) = '1' then
                    -- the integer bit: a = 1.0 (an operand never exceeds 1.0)
                    s_out <= ONE;
                else
                    -- T_t(a) + C <= 1.0 for every a < 1.0 (the bounds on t and C)
                    sq    := resize(folded_square(s_in, TRUNC) + C, 1, -2 * P,
                                     fixed_wrap, fixed_truncate);
                    s_out <= round_to(sq, 0, -F, RND);
                end if;
            end if;
        end if;
    end process;
end architecture rtl;
