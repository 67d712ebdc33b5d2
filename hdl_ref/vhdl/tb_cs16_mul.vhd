-- tb_cs16_mul.vhd -- checks cs16_pkg.mul (the limb multiply the datapath uses) bit for bit
-- against fixed_pkg's "*": operand widths 1 ..= 64 in steps, binary points at several
-- places, all-zero, all-one and pseudo-random operands. Ends with "P passed, F failed" (one
-- count per product); exit status 0 only if F = 0.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use ieee.math_real.all;
use ieee.fixed_pkg.all;
use work.cs16_pkg.all;
use work.cs16_tb_pkg.all;

entity tb_cs16_mul is
    generic (
        SEED    : positive := 1;
        SAMPLES : positive := 12     -- random operand pairs per pair of formats
    );
end entity tb_cs16_mul;

architecture sim of tb_cs16_mul is
begin
    process
        variable s1     : positive := SEED;
        variable s2     : positive := 4711;
        variable passed : natural  := 0;
        variable failed : natural  := 0;

        impure function random_bits(w : positive) return std_logic_vector is
            variable v : std_logic_vector(w - 1 downto 0);
            variable r : real;
        begin
            for i in v'range loop
                uniform(s1, s2, r);
                v(i) := '1' when r >= 0.5 else '0';
            end loop;
            return v;
        end function;

        -- a: ufixed(ha downto ha - wa + 1), b: ufixed(hb downto hb - wb + 1)
        procedure check(wa, wb, ha, hb : integer) is
            variable a : ufixed(ha downto ha - wa + 1);
            variable b : ufixed(hb downto hb - wb + 1);
            variable want, got : ufixed(ha + hb + 1 downto ha + hb - wa - wb + 2);
        begin
            for k in 0 to SAMPLES + 1 loop
                if k = 0 then
                    a := (others => '0');
                    b := to_ufixed(random_bits(wb), b'high, b'low);
                elsif k = 1 then
                    a := (others => '1');
                    b := (others => '1');
                else
                    a := to_ufixed(random_bits(wa), a'high, a'low);
                    b := to_ufixed(random_bits(wb), b'high, b'low);
                end if;
                want := a * b;
                got  := mul(a, b);
                if got = want and got'high = want'high and got'low = want'low then
                    passed := passed + 1;
                else
                    failed := failed + 1;
                    if failed <= 20 then
                        print("mul(" & hex(to_slv(a)) & " [" & integer'image(a'high) & " downto " &
                              integer'image(a'low) & "], " & hex(to_slv(b)) & ") = " &
                              hex(to_slv(got)) & ", ""*"" gives " & hex(to_slv(want)));
                    end if;
                end if;
            end loop;
        end procedure;
    begin
        for wa in 1 to 64 loop
            for wb in 1 to 64 loop
                if (wa mod 7 = 1 or wa mod 15 <= 1) and (wb mod 5 = 1 or wb mod 15 <= 1) then
                    check(wa, wb, 0, 0);
                    check(wa, wb, 10, -3);
                end if;
            end loop;
        end loop;
        finish("", passed + failed, passed + failed, passed, false);
        wait;
    end process;
end architecture sim;
