-- tb_cs16.vhd -- self-checking vector testbench of cs16_pipeline (VHDL-2008, std.textio).
--
-- Reads a glint golden-vector file (readmemh text: one vector per line, ceil(VEC_W/4) hex
-- digits, fields packed MSB first at the manifest's lsb/width), drives x, n (and nl) into
-- the pipeline with random idle cycles and compares lobe and result with the expected fields
-- exactly, in order, each LATENCY cycles after its input (when LATENCY >= 0).
--
-- Prints the first SHOW mismatches as
--   line L: x=0x.. n=N [nl=0x..] => lobe 0x.. (expected 0x..), out 0x.. (expected 0x..)
-- with 1-based line numbers of the file, and always ends with the line
--   P passed, F failed
-- where F = COUNT - P: a vector that was not read (short file, unreadable or malformed
-- line), not answered or answered wrongly is a failure. Exit status 0 only if F = 0
-- (std.env.stop(1) otherwise; on success the summary is the last line of the output).
--
-- Lines may carry // comments; blank lines are skipped. Anything else but hex digits (in
-- particular x/z), a wrong number of digits, set pad bits above VEC_W or an input out of
-- range (x > 2^F_IN, n outside 16 ..= 1024, nl > 2^F_NLIN) ends the run with an error line.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use ieee.math_real.all;
use std.textio.all;
use work.cs16_pkg.all;
use work.cs16_tb_pkg.all;

entity tb_cs16 is
    generic (
        -- the run: vector file, number of vectors to check, idle pattern, listed mismatches
        VECTORS   : string   := "vectors.hex";
        COUNT     : natural  := 0;
        SEED      : positive := 1;
        IDLE      : natural  := 25;      -- percent idle input cycles
        SHOW      : natural  := 20;
        LATENCY   : integer  := -1;      -- expected latency in cycles; -1: not checked
        -- the layout (manifest `fields`, `width`); a width of -1 means the DUT's width
        VEC_W     : positive := 1;
        X_LSB     : natural  := 0;
        X_W       : integer  := -1;
        N_LSB     : natural  := 0;
        N_W       : integer  := -1;
        NL_LSB    : natural  := 0;
        NL_W      : integer  := -1;      -- 0 when the set has no nl field
        LOBE_LSB  : natural  := 0;
        LOBE_W    : integer  := -1;
        OUT_LSB   : natural  := 0;
        OUT_W     : integer  := -1;
        -- the pipeline (cs16_pipeline, manifest `rtl.params`)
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
        COEF_A    : string   := "0";
        COEF_B    : string   := "0";
        COEF_ROM  : string   := "coef_rom.hex";
        F_OUT     : positive := 16;
        I_OUT     : natural  := 8;
        RND_OUT   : natural  := 0;
        OVF_OUT   : natural  := 0
    );
end entity tb_cs16;

architecture sim of tb_cs16 is
    constant W_OUT : positive := result_width(HAS_NL, HAS_COEF, F_SQ4, F_NL, I_OUT, F_OUT);
    constant HALF  : time     := 5 ns;

    signal clk       : std_logic := '0';
    signal rst       : std_logic := '1';
    signal in_valid  : std_logic := '0';
    signal x         : std_logic_vector(F_IN downto 0)   := (others => '0');
    signal n         : std_logic_vector(10 downto 0)     := std_logic_vector(to_unsigned(16, 11));
    signal nl        : std_logic_vector(F_NLIN downto 0) := (others => '0');
    signal out_valid : std_logic;
    signal lobe      : std_logic_vector(F_SQ4 downto 0);
    signal result    : std_logic_vector(W_OUT - 1 downto 0);
begin
    dut : entity work.cs16_pipeline
        generic map (
            F_IN => F_IN, F_MUL => F_MUL, RND_MUL => RND_MUL,
            F_SQ1 => F_SQ1, RND_SQ1 => RND_SQ1, TRUNC_SQ1 => TRUNC_SQ1, COMP_SQ1 => COMP_SQ1,
            F_SQ2 => F_SQ2, RND_SQ2 => RND_SQ2, TRUNC_SQ2 => TRUNC_SQ2, COMP_SQ2 => COMP_SQ2,
            F_SQ3 => F_SQ3, RND_SQ3 => RND_SQ3, TRUNC_SQ3 => TRUNC_SQ3, COMP_SQ3 => COMP_SQ3,
            F_SQ4 => F_SQ4, RND_SQ4 => RND_SQ4, TRUNC_SQ4 => TRUNC_SQ4, COMP_SQ4 => COMP_SQ4,
            HAS_NL => HAS_NL, F_NLIN => F_NLIN, F_NL => F_NL, RND_NL => RND_NL,
            HAS_COEF => HAS_COEF, C_FRAC => C_FRAC, C_INT => C_INT, COEF_KIND => COEF_KIND,
            COEF_A => COEF_A, COEF_B => COEF_B, COEF_ROM => COEF_ROM,
            F_OUT => F_OUT, I_OUT => I_OUT, RND_OUT => RND_OUT, OVF_OUT => OVF_OUT)
        port map (
            clk => clk, rst => rst, in_valid => in_valid, x => x, n => n, nl => nl,
            out_valid => out_valid, lobe => lobe, result => result);

    main : process
        constant DIGITS : positive := (VEC_W + 3) / 4;
        constant XW     : natural  := F_IN + 1;
        constant NLW    : natural  := pick(HAS_NL /= 0, F_NLIN + 1, 0);
        constant LW     : natural  := F_SQ4 + 1;
        constant QSIZE  : positive := 64;          -- more than any latency in flight

        type entry_t is record
            vec_no  : natural;                     -- vectors counted from 1 in file order
            line_no : natural;
            cycle   : natural;
            x       : std_logic_vector(F_IN downto 0);
            n       : std_logic_vector(10 downto 0);
            nl      : std_logic_vector(F_NLIN downto 0);
            lobe    : std_logic_vector(F_SQ4 downto 0);
            result  : std_logic_vector(W_OUT - 1 downto 0);
        end record;
        type queue_t is array (0 to QSIZE - 1) of entry_t;

        file     vf       : text;
        variable o        : line;
        variable queue    : queue_t;
        variable head     : natural := 0;
        variable inflight : natural := 0;
        variable e        : entry_t;
        variable line_no  : natural := 0;
        variable vec_no   : natural := 0;
        variable sent     : natural := 0;
        variable passed   : natural := 0;
        variable mism     : natural := 0;          -- wrong or late answers
        variable cycle    : natural := 0;
        variable quiet    : natural := 0;          -- cycles since the last output
        variable reading  : boolean := true;       -- more vectors to read
        variable broken   : boolean := false;      -- the run is broken (stops reading)
        variable s1       : positive := SEED;
        variable s2       : positive := 7919;
        variable r        : real;

        procedure fail_run(msg : string) is
        begin
            print("error: " & msg);
            broken  := true;
            reading := false;
        end procedure;

        -- decimal of a small unsigned field (n)
        function dec(v : std_logic_vector) return string is
        begin
            return integer'image(to_integer(unsigned(v)));
        end function;

        -- above 1.0 = 2^f: the bit of 1.0 set and any fraction bit set too
        function above_one(v : std_logic_vector; f : natural) return boolean is
        begin
            return v(f) = '1' and unsigned(v(f - 1 downto 0)) /= 0;
        end function;

        -- The next vector of the file into e (got = true), or got = false at the end of the
        -- file or on a malformed line (then fail_run has been called).
        procedure read_vector(got : out boolean) is
            variable vec : std_logic_vector(4 * DIGITS - 1 downto 0);
            variable ok  : boolean;
            variable err : line;
        begin
            got := false;
            read_hex_vector(vf, line_no, VEC_W, vec, ok, err);
            if err /= null then
                fail_run(err.all);
                return;
            elsif not ok then
                return;                                              -- end of the file
            end if;
            vec_no    := vec_no + 1;
            e.vec_no  := vec_no;
            e.line_no := line_no;
            e.x       := vec(X_LSB + XW - 1 downto X_LSB);
            e.n       := vec(N_LSB + 10 downto N_LSB);
            e.nl      := (others => '0');
            if NLW > 0 then
                e.nl := vec(NL_LSB + NLW - 1 downto NL_LSB);
            end if;
            e.lobe    := vec(LOBE_LSB + LW - 1 downto LOBE_LSB);
            e.result  := vec(OUT_LSB + W_OUT - 1 downto OUT_LSB);
            if above_one(e.x, F_IN) then
                fail_run("line " & integer'image(line_no) & ": x = " & hex(e.x) &
                         " is above 1.0 = 2^F_IN");
            elsif to_integer(unsigned(e.n)) < 16 or to_integer(unsigned(e.n)) > 1024 then
                fail_run("line " & integer'image(line_no) & ": n = " & dec(e.n) &
                         " is outside 16 ..= 1024");
            elsif NLW > 0 and above_one(e.nl, F_NLIN) then
                fail_run("line " & integer'image(line_no) & ": nl = " & hex(e.nl) &
                         " is above 1.0 = 2^F_NLIN");
            else
                got := true;
            end if;
        end procedure;

        procedure check_width(what : string; given, actual : integer) is
        begin
            if given >= 0 and given /= actual then
                fail_run("field " & what & " is " & integer'image(given) &
                         " bits wide in the layout, the pipeline's is " & integer'image(actual));
            end if;
        end procedure;

        procedure check_field(what : string; lsb, width : natural) is
        begin
            if width > 0 and lsb + width > VEC_W then
                fail_run("field " & what & " (lsb " & integer'image(lsb) & ", width " &
                         integer'image(width) & ") does not fit VEC_W = " & integer'image(VEC_W));
            end if;
        end procedure;

        procedure check_output is
            variable same : boolean;
        begin
            if inflight = 0 then
                fail_run("an output without a pending input (cycle " &
                         integer'image(cycle) & ")");
                return;
            end if;
            e        := queue(head);
            head     := (head + 1) mod QSIZE;
            inflight := inflight - 1;
            quiet    := 0;
            same     := lobe = e.lobe and result = e.result;
            if same and (LATENCY < 0 or cycle - e.cycle = LATENCY) then
                passed := passed + 1;
                return;
            end if;
            mism := mism + 1;
            if mism <= SHOW then
                -- numbered like glint verify: the vector from 1, its line when another
                write(o, "vector " & integer'image(e.vec_no));
                if e.line_no /= e.vec_no then
                    write(o, " (line " & integer'image(e.line_no) & ")");
                end if;
                write(o, ": x=" & hex(e.x) & " n=" & dec(e.n));
                if NLW > 0 then
                    write(o, " nl=" & hex(e.nl));
                end if;
                write(o, " => lobe " & hex(lobe) & " (expected " & hex(e.lobe) & "), out " &
                         hex(result) & " (expected " & hex(e.result) & ")");
                if not (LATENCY < 0 or cycle - e.cycle = LATENCY) then
                    write(o, ", after " & integer'image(cycle - e.cycle) &
                             " cycles (expected " & integer'image(LATENCY) & ")");
                end if;
                writeline(output, o);
            end if;
        end procedure;

        variable got : boolean;
    begin
        -- the layout must match the pipeline's ports
        check_width("x", X_W, XW);
        check_width("n", N_W, 11);
        check_width("nl", NL_W, NLW);
        check_width("lobe", LOBE_W, LW);
        check_width("out", OUT_W, W_OUT);
        check_field("x", X_LSB, XW);
        check_field("n", N_LSB, 11);
        check_field("nl", NL_LSB, NLW);
        check_field("lobe", LOBE_LSB, LW);
        check_field("out", OUT_LSB, W_OUT);
        if not broken then
            open_vectors(vf, VECTORS, COUNT, got);
            broken  := not got;
            reading := got;
        end if;

        -- two reset cycles
        for i in 1 to 2 loop
            clk <= '0';
            wait for HALF;
            clk <= '1';
            wait for HALF;
        end loop;
        rst <= '0';

        -- one clock cycle per iteration: outputs are sampled and inputs changed while clk is
        -- low, the pipeline registers them at the rising edge
        while not broken loop
            clk <= '0';
            wait for HALF;
            if out_valid = '1' then
                check_output;
            elsif inflight > 0 then
                quiet := quiet + 1;
                if quiet > QSIZE then
                    fail_run("no output for " & integer'image(QSIZE) & " cycles (line " &
                             integer'image(queue(head).line_no) & " pending)");
                end if;
            end if;
            got := false;
            if reading and sent < COUNT then
                uniform(s1, s2, r);
                if r * 100.0 >= real(IDLE) then
                    read_vector(got);
                    reading := got;
                end if;
            end if;
            if got then
                e.cycle := cycle;
                queue((head + inflight) mod QSIZE) := e;
                inflight := inflight + 1;
                sent     := sent + 1;
                x        <= e.x;
                n        <= e.n;
                nl       <= e.nl;
                in_valid <= '1';
            else
                in_valid <= '0';
            end if;
            exit when (not reading or sent = COUNT) and inflight = 0;
            clk   <= '1';
            wait for HALF;
            cycle := cycle + 1;
        end loop;

        finish(VECTORS, COUNT, sent, passed, broken);
        wait;   -- the clock has stopped: the simulation ends, exit status 0
    end process;
end architecture sim;
