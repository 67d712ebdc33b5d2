-- tb_cs16_square.vhd -- self-checking testbench of one squaring stage (cs16_square), for the
-- truncated squarers, which no glint golden set exercises yet.
--
-- Vector file (cs16_tb_pkg format): one line per operand, [a : F_PREV+1][s : F+1] packed
-- MSB first, s the expected stage result. Every operand goes in on consecutive cycles; each
-- result is compared one cycle later. Prints the first SHOW mismatches with 1-based line
-- numbers and ends with "P passed, F failed" (F = COUNT - P); exit status 0 only if F = 0.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use ieee.fixed_pkg.all;
use std.textio.all;
use work.cs16_tb_pkg.all;

entity tb_cs16_square is
    generic (
        VECTORS : string   := "square.hex";
        COUNT   : natural  := 0;
        SHOW    : natural  := 20;
        F_PREV  : positive := 16;
        F       : positive := 16;
        RND     : natural  := 0;
        TRUNC   : natural  := 0;
        COMP    : string   := "0"
    );
end entity tb_cs16_square;

architecture sim of tb_cs16_square is
    constant VEC_W : positive := F_PREV + F + 2;
    constant HALF  : time     := 5 ns;

    signal clk       : std_logic := '0';
    signal rst       : std_logic := '1';
    signal in_valid  : std_logic := '0';
    signal s_in      : ufixed(0 downto -F_PREV) := (others => '0');
    signal out_valid : std_logic;
    signal s_out     : ufixed(0 downto -F);
begin
    dut : entity work.cs16_square
        generic map (F_PREV => F_PREV, F => F, RND => RND, TRUNC => TRUNC, COMP => COMP)
        port map (clk => clk, rst => rst, in_valid => in_valid, s_in => s_in,
                  out_valid => out_valid, s_out => s_out);

    main : process
        file     vf      : text;
        variable vec     : std_logic_vector(4 * ((VEC_W + 3) / 4) - 1 downto 0);
        variable got     : boolean;
        variable err     : line;
        variable line_no : natural := 0;
        variable pending : boolean := false;        -- an operand is in the stage
        variable p_line  : natural;
        variable p_a     : std_logic_vector(F_PREV downto 0);
        variable p_s     : std_logic_vector(F downto 0);
        variable sent    : natural := 0;
        variable passed  : natural := 0;
        variable mism    : natural := 0;
        variable broken  : boolean;
    begin
        open_vectors(vf, VECTORS, COUNT, got);
        broken := not got;
        clk <= '0';
        wait for HALF;
        clk <= '1';
        wait for HALF;
        rst <= '0';
        while not broken loop
            clk <= '0';
            wait for HALF;
            if pending then
                if out_valid = '1' and to_slv(s_out) = p_s then
                    passed := passed + 1;
                else
                    mism := mism + 1;
                    if mism <= SHOW then
                        print("line " & integer'image(p_line) & ": a=" & hex(p_a) & " => " &
                              hex(to_slv(s_out)) & " (expected " & hex(p_s) & ")");
                    end if;
                end if;
                pending := false;
            end if;
            got := false;
            if sent < COUNT then
                read_hex_vector(vf, line_no, VEC_W, vec, got, err);
                if err /= null then
                    print("error: " & err.all);
                    broken := true;
                end if;
            end if;
            exit when not got;
            p_line   := line_no;
            p_a      := vec(F_PREV + F + 1 downto F + 1);
            p_s      := vec(F downto 0);
            pending  := true;
            sent     := sent + 1;
            s_in     <= to_ufixed(std_ulogic_vector(p_a), 0, -F_PREV);
            in_valid <= '1';
            clk      <= '1';
            wait for HALF;
        end loop;
        finish(VECTORS, COUNT, sent, passed, broken);
        wait;   -- the clock has stopped: the simulation ends, exit status 0
    end process;
end architecture sim;
