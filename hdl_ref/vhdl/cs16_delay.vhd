-- cs16_delay.vhd -- N-cycle shift register for the side-band signals n, nl and lobe
-- (N = 0: a wire). Not reset (the values are qualified by the pipeline's valid chain);
-- initialised to 0 so that the combinational c(n) lookup never sees an undefined n.
library ieee;
use ieee.std_logic_1164.all;

entity cs16_delay is
    generic (
        W : positive := 1;
        N : natural  := 1
    );
    port (
        clk : in  std_logic;
        d   : in  std_logic_vector(W - 1 downto 0);
        q   : out std_logic_vector(W - 1 downto 0) := (others => '0')
    );
end entity cs16_delay;

architecture rtl of cs16_delay is
begin
    g_wire : if N = 0 generate
        q <= d;
    end generate;

    g_shift : if N > 0 generate
        type taps_t is array (1 to N) of std_logic_vector(W - 1 downto 0);
        signal taps : taps_t := (others => (others => '0'));
    begin
        process (clk)
        begin
            if rising_edge(clk) then
                taps <= d & taps(1 to N - 1);
            end if;
        end process;
        q <= taps(N);
    end generate;
end architecture rtl;
