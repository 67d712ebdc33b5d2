-- cs16_coef.vhd -- stage `coef` of docs/datapath.md, one register stage.
--
--   c(n) = COEF_A * n + COEF_B        COEF_KIND 0, linear, exact
--        = ROM[n - 16]                COEF_KIND 1, 1009 entries read from the file COEF_ROM
--          UQ(C_INT).C_FRAC
--   y    = round(pre * c(n), F_PRE + C_FRAC, F_OUT, RND)
--   out  = min(y, 2^(I_OUT+F_OUT) - 1)      OVF 0, saturate  (fixed_pkg fixed_saturate)
--        = y mod 2^(I_OUT+F_OUT)            OVF 1, wrap      (fixed_pkg fixed_wrap)
--          UQ(I_OUT).F_OUT
--
-- pre is the previous stage's output, UQ1.F_PRE (<= 1.0). COEF_A / COEF_B are the raw
-- quantized constants A_raw / B_raw as decimal strings of any length (they may exceed VHDL's
-- integer range). The config guarantees c(n) < 2^C_INT for every n in 16 ..= 1024.
--
-- The coefficient lookup / constant multiply-add is combinational in front of the product.
-- The ROM is a constant array initialised from the file at elaboration (one hex word per
-- line, line i = c(16 + i)); synthesis tools that read files at elaboration (Vivado,
-- Quartus, GHDL synth) map it to LUT ROM or block RAM.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use ieee.fixed_float_types.all;
use ieee.fixed_pkg.all;
use std.textio.all;
use work.cs16_pkg.all;

entity cs16_coef is
    generic (
        F_PRE     : positive := 16;
        C_FRAC    : positive := 16;
        C_INT     : natural  := 8;
        COEF_KIND : natural  := 0;
        COEF_A    : string   := "0";
        COEF_B    : string   := "0";
        COEF_ROM  : string   := "coef_rom.hex";
        F_OUT     : positive := 16;
        I_OUT     : natural  := 8;
        RND       : natural  := 0;
        OVF       : natural  := 0
    );
    port (
        clk       : in  std_logic;
        rst       : in  std_logic;
        in_valid  : in  std_logic;
        pre       : in  ufixed(0 downto -F_PRE);
        n         : in  std_logic_vector(10 downto 0);
        out_valid : out std_logic;
        result    : out ufixed(I_OUT - 1 downto -F_OUT)
    );
end entity cs16_coef;

architecture rtl of cs16_coef is
    subtype coef_t is ufixed(C_INT - 1 downto -C_FRAC);
    constant W_C : positive := C_INT + C_FRAC;
    signal c     : coef_t;                      -- c(n)
begin
    assert COEF_KIND <= 1
        report "cs16_coef: COEF_KIND=" & natural'image(COEF_KIND) & " (0 linear, 1 ROM)"
        severity failure;
    assert OVF <= 1
        report "cs16_coef: OVF_OUT=" & natural'image(OVF) & " (0 saturate, 1 wrap)"
        severity failure;
    assert RND <= RND_HALF_EVEN
        report "cs16_coef: RND_OUT=" & natural'image(RND) & " (allowed 0..4)" severity failure;

    g_linear : if COEF_KIND = 0 generate
        constant A : coef_t :=
            to_ufixed(std_ulogic_vector(parse_const(COEF_A, W_C, "COEF_A")), coef_t'high, coef_t'low);
        constant B : coef_t :=
            to_ufixed(std_ulogic_vector(parse_const(COEF_B, W_C, "COEF_B")), coef_t'high, coef_t'low);
        signal n_int : ufixed(10 downto 0);
    begin
        n_int <= to_ufixed(std_ulogic_vector(n), 10, 0);
        -- A*n + B is exact; it fits UQ(C_INT).C_FRAC by construction of the config
        c <= resize(mul(A, n_int) + B, coef_t'high, coef_t'low, fixed_wrap, fixed_truncate);
    end generate;

    g_rom : if COEF_KIND = 1 generate
        type rom_t is array (0 to 1008) of coef_t;

        impure function load_rom(name : string) return rom_t is
            -- (a missing file stops the elaboration with the simulator's message)
            file     f      : text open read_mode is name;
            variable l      : line;
            variable word   : std_logic_vector(W_C - 1 downto 0);
            variable good   : boolean;
            variable rom    : rom_t;
        begin
            for i in rom_t'range loop
                assert not endfile(f)
                    report "COEF_ROM " & name & ": " & integer'image(i) &
                           " lines, 1009 expected" severity failure;
                readline(f, l);
                hread(l, word, good);
                assert good
                    report "COEF_ROM " & name & ": line " & integer'image(i + 1) &
                           " is not a hex word of at most " & positive'image(W_C) & " bits"
                    severity failure;
                rom(i) := to_ufixed(std_ulogic_vector(word), coef_t'high, coef_t'low);
            end loop;
            return rom;
        end function load_rom;

        constant ROM : rom_t := load_rom(COEF_ROM);
    begin
        -- index n - 16; an n outside 16 ..= 1024 (not a legal input) reads 0
        process (n)
            variable i : integer;
        begin
            i := to_integer(unsigned(n)) - 16;
            if i >= 0 and i <= 1008 then
                c <= ROM(i);
            else
                c <= (others => '0');
            end if;
        end process;
    end generate;

    process (clk)
        -- pre <= 1 and c < 2^C_INT, so y <= 2^C_INT (one carry bit of the rounding included)
        variable y : ufixed(C_INT downto -F_OUT);
    begin
        if rising_edge(clk) then
            if rst = '1' then
                out_valid <= '0';
            else
                out_valid <= in_valid;
            end if;
            if in_valid = '1' then
                y := round_to(mul(pre, c), C_INT, -F_OUT, RND);
                if OVF = OVF_SATURATE then
                    result <= resize(y, I_OUT - 1, -F_OUT, fixed_saturate, fixed_truncate);
                else
                    result <= resize(y, I_OUT - 1, -F_OUT, fixed_wrap, fixed_truncate);
                end if;
            end if;
        end if;
    end process;
end architecture rtl;
