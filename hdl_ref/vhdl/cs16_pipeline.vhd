-- cs16_pipeline.vhd -- VHDL-2008 reference of the cs_16 datapath (docs/datapath.md), the
-- same datapath, generics, ports and timing as the Verilog cs16_pipeline in hdl_ref/.
--
-- Stages, one register stage each:
--   1 submul  d = 1 - x,  m = round(n*d/16, F_IN+4 -> F_MUL, RND_MUL)       UQ7.F_MUL
--   2 clamp   b = m >= 1 ? 0 : 1 - m                                        UQ1.F_MUL
--   3..6 sq1..sq4  s_k = round(s_{k-1}^2, 2F_{k-1} -> F_SQk, RND_SQk)       cs16_square
--             (truncated squarer when TRUNC_SQk > 0 or COMP_SQk /= "0")
--   7 nl      (HAS_NL)   t = round(s_4*nl, F_SQ4+F_NLIN -> F_NL, RND_NL)    UQ1.F_NL
--   8 coef    (HAS_COEF) y = round(pre*c(n)), saturate / wrap             cs16_coef
--
-- LATENCY = 6 + HAS_NL + HAS_COEF clock cycles from (in_valid, x, n, nl) to
-- (out_valid, lobe, result). `lobe` (= s_4) is delayed so that it leaves with `result`, the
-- output of the last stage that exists (the Verilog port `out`; `out` is reserved in VHDL):
--   HAS_COEF : UQ(I_OUT).F_OUT (I_OUT + F_OUT bits)
--   HAS_NL   : UQ1.F_NL        (F_NL + 1 bits)
--   else     : UQ1.F_SQ4       (F_SQ4 + 1 bits, equal to lobe)
--
-- One new input per cycle, no back-pressure. rst is synchronous, active high, and clears the
-- valid chain only; data registers load only when their input is valid. Inputs are expected
-- in range: x in 0 ..= 2^F_IN, n in 16 ..= 1024, nl in 0 ..= 2^F_NLIN (ignored if HAS_NL = 0).
-- Rounding codes: 0 trunc, 1 ceil, 2 half-up, 3 half-down, 4 half-even (cs16_pkg).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use ieee.fixed_float_types.all;
use ieee.fixed_pkg.all;
use work.cs16_pkg.all;

entity cs16_pipeline is
    generic (
        F_IN      : positive := 16;
        F_MUL     : positive := 16;
        RND_MUL   : natural  := 0;
        F_SQ1     : positive := 16;
        RND_SQ1   : natural  := 0;
        TRUNC_SQ1 : natural  := 0;
        COMP_SQ1  : string   := "0";
        F_SQ2     : positive := 16;
        RND_SQ2   : natural  := 0;
        TRUNC_SQ2 : natural  := 0;
        COMP_SQ2  : string   := "0";
        F_SQ3     : positive := 16;
        RND_SQ3   : natural  := 0;
        TRUNC_SQ3 : natural  := 0;
        COMP_SQ3  : string   := "0";
        F_SQ4     : positive := 16;
        RND_SQ4   : natural  := 0;
        TRUNC_SQ4 : natural  := 0;
        COMP_SQ4  : string   := "0";
        HAS_NL    : natural  := 0;
        F_NLIN    : positive := 16;
        F_NL      : positive := 16;
        RND_NL    : natural  := 0;
        HAS_COEF  : natural  := 0;
        C_FRAC    : positive := 16;
        C_INT     : natural  := 8;
        COEF_KIND : natural  := 0;
        COEF_A    : string   := "0";     -- decimal, any length
        COEF_B    : string   := "0";     -- decimal, any length
        COEF_ROM  : string   := "coef_rom.hex";
        F_OUT     : positive := 16;
        I_OUT     : natural  := 8;
        RND_OUT   : natural  := 0;
        OVF_OUT   : natural  := 0
    );
    port (
        clk       : in  std_logic;
        rst       : in  std_logic;
        in_valid  : in  std_logic;
        x         : in  std_logic_vector(F_IN downto 0);
        n         : in  std_logic_vector(10 downto 0);
        nl        : in  std_logic_vector(F_NLIN downto 0);
        out_valid : out std_logic;
        lobe      : out std_logic_vector(F_SQ4 downto 0);
        result    : out std_logic_vector(
                        result_width(HAS_NL, HAS_COEF, F_SQ4, F_NL, I_OUT, F_OUT) - 1 downto 0)
    );
end entity cs16_pipeline;

architecture rtl of cs16_pipeline is
    constant LATENCY : positive := 6 + HAS_NL + HAS_COEF;
    constant F_PRE   : positive := pick(HAS_NL /= 0, F_NL, F_SQ4);   -- fraction bits into coef

    signal v1, v2, v3, v4, v5, v6, v7 : std_logic;
    signal m  : ufixed(6 downto -F_MUL);     -- UQ7.F_MUL, m <= 64
    signal b  : ufixed(0 downto -F_MUL);
    signal s1 : ufixed(0 downto -F_SQ1);
    signal s2 : ufixed(0 downto -F_SQ2);
    signal s3 : ufixed(0 downto -F_SQ3);
    signal s4 : ufixed(0 downto -F_SQ4);
    signal pre : ufixed(0 downto -F_PRE);    -- input of coef: the nl output, else s4
begin
    assert HAS_NL <= 1 and HAS_COEF <= 1
        report "cs16_pipeline: HAS_NL and HAS_COEF are 0 or 1" severity failure;
    assert RND_MUL <= RND_HALF_EVEN and RND_NL <= RND_HALF_EVEN
        report "cs16_pipeline: RND_MUL / RND_NL out of 0..4" severity failure;

    -- ---- 1 submul: d = 1 - x, m = round(n*d/16) -----------------------------------------
    stage_submul : process (clk)
        constant ONE : ufixed(0 downto -F_IN) := (0 => '1', others => '0');
        variable d   : ufixed(0 downto -F_IN);
        variable nd  : ufixed(11 downto -F_IN);
    begin
        if rising_edge(clk) then
            if rst = '1' then
                v1 <= '0';
            else
                v1 <= in_valid;
            end if;
            if in_valid = '1' then
                d  := resize(ONE - as_ufixed(x, 0, -F_IN), 0, -F_IN, fixed_wrap, fixed_truncate);
                nd := mul(as_ufixed(n, 10, 0), d);
                -- the /16 moves the binary point: n*d has F_IN + 4 fraction bits
                m  <= round_to(scalb(nd, -4), 6, -F_MUL, RND_MUL);
            end if;
        end if;
    end process;

    -- ---- 2 clamp: b = m >= 1 ? 0 : 1 - m --------------------------------------------------
    stage_clamp : process (clk)
        constant ONE : ufixed(0 downto -F_MUL) := (0 => '1', others => '0');
    begin
        if rising_edge(clk) then
            if rst = '1' then
                v2 <= '0';
            else
                v2 <= v1;
            end if;
            if v1 = '1' then
                if (or m(6 downto 0)) = '1' then      -- m >= 1.0: an integer bit is set
                    b <= (others => '0');
                else
                    b <= resize(ONE - m, 0, -F_MUL, fixed_wrap, fixed_truncate);
                end if;
            end if;
        end if;
    end process;

    -- ---- 3..6 sq1..sq4 -----------------------------------------------------------------------
    u_sq1 : entity work.cs16_square
        generic map (F_PREV => F_MUL, F => F_SQ1, RND => RND_SQ1, TRUNC => TRUNC_SQ1, COMP => COMP_SQ1)
        port map (clk => clk, rst => rst, in_valid => v2, s_in => b, out_valid => v3, s_out => s1);
    u_sq2 : entity work.cs16_square
        generic map (F_PREV => F_SQ1, F => F_SQ2, RND => RND_SQ2, TRUNC => TRUNC_SQ2, COMP => COMP_SQ2)
        port map (clk => clk, rst => rst, in_valid => v3, s_in => s1, out_valid => v4, s_out => s2);
    u_sq3 : entity work.cs16_square
        generic map (F_PREV => F_SQ2, F => F_SQ3, RND => RND_SQ3, TRUNC => TRUNC_SQ3, COMP => COMP_SQ3)
        port map (clk => clk, rst => rst, in_valid => v4, s_in => s2, out_valid => v5, s_out => s3);
    u_sq4 : entity work.cs16_square
        generic map (F_PREV => F_SQ3, F => F_SQ4, RND => RND_SQ4, TRUNC => TRUNC_SQ4, COMP => COMP_SQ4)
        port map (clk => clk, rst => rst, in_valid => v5, s_in => s3, out_valid => v6, s_out => s4);

    -- lobe leaves together with result
    u_dly_lobe : entity work.cs16_delay
        generic map (W => F_SQ4 + 1, N => LATENCY - 6)
        port map (clk => clk, d => to_slv(s4), q => lobe);

    -- ---- 7 nl (optional): t = round(s4 * nl) --------------------------------------------
    g_nl : if HAS_NL /= 0 generate
        signal nl_d : std_logic_vector(F_NLIN downto 0);   -- nl, aligned with s4
    begin
        u_dly_nl : entity work.cs16_delay
            generic map (W => F_NLIN + 1, N => 6)
            port map (clk => clk, d => nl, q => nl_d);

        stage_nl : process (clk)
        begin
            if rising_edge(clk) then
                if rst = '1' then
                    v7 <= '0';
                else
                    v7 <= v6;
                end if;
                if v6 = '1' then
                    pre <= round_to(mul(s4, as_ufixed(nl_d, 0, -F_NLIN)), 0, -F_NL, RND_NL);
                end if;
            end if;
        end process;
    end generate;

    g_no_nl : if HAS_NL = 0 generate
        v7  <= v6;
        pre <= s4;
    end generate;

    -- ---- 8 coef (optional) ------------------------------------------------------------------
    g_coef : if HAS_COEF /= 0 generate
        signal n_d : std_logic_vector(10 downto 0);        -- n, aligned with pre
        signal y   : ufixed(I_OUT - 1 downto -F_OUT);
    begin
        u_dly_n : entity work.cs16_delay
            generic map (W => 11, N => LATENCY - 1)
            port map (clk => clk, d => n, q => n_d);

        u_coef : entity work.cs16_coef
            generic map (F_PRE => F_PRE, C_FRAC => C_FRAC, C_INT => C_INT,
                         COEF_KIND => COEF_KIND, COEF_A => COEF_A, COEF_B => COEF_B,
                         COEF_ROM => COEF_ROM, F_OUT => F_OUT, I_OUT => I_OUT,
                         RND => RND_OUT, OVF => OVF_OUT)
            port map (clk => clk, rst => rst, in_valid => v7, pre => pre, n => n_d,
                      out_valid => out_valid, result => y);
        result <= to_slv(y);
    end generate;

    g_no_coef : if HAS_COEF = 0 generate
        out_valid <= v7;
        result    <= to_slv(pre);
    end generate;
end architecture rtl;
