-- cs16_tb_pkg.vhd -- vector-file reading and printing shared by the testbenches.
--
-- A vector file is readmemh text: one vector per line, a hex word of exactly
-- ceil(VEC_W/4) digits (fields packed MSB first), bits above VEC_W zero. // starts a
-- comment; blank and comment-only lines are skipped. Line numbers count every line from 1
-- (as `glint verify` does).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use std.textio.all;

package cs16_tb_pkg is
    -- The next vector of f into vec (vec'length = 4 * ceil(vec_w / 4), right-aligned);
    -- line_no is the number of the last line read. got = false at the end of the file, or
    -- on a malformed line: then err holds the message (null otherwise).
    procedure read_hex_vector(file f : text; line_no : inout natural; vec_w : positive;
                              vec : out std_logic_vector; got : out boolean;
                              err : inout line);

    -- Opens the vector file `name`; ok = false (and an error line) when COUNT < 1 or the file
    -- cannot be opened.
    procedure open_vectors(file f : text; name : string; count : natural; ok : out boolean);

    -- The end of a run: an error line when the file held fewer than `count` vectors (unless
    -- the run broke off with its own error), the summary "P passed, F failed" with
    -- F = count - passed (at least 1 when broken), and std.env.stop(1) (exit status 1) on any
    -- failure. On success it returns; the caller then stops its clock and waits, so that the
    -- simulation ends with exit status 0 and the summary as its last line.
    procedure finish(name : string; count, sent, passed : natural; broken : boolean);

    -- "0x" & the hex digits of v
    function hex(v : std_logic_vector) return string;

    -- one line on stdout (no simulator prefix)
    procedure print(msg : string);
end package cs16_tb_pkg;

package body cs16_tb_pkg is
    procedure read_hex_vector(file f : text; line_no : inout natural; vec_w : positive;
                              vec : out std_logic_vector; got : out boolean;
                              err : inout line) is
        constant DIGITS : positive := (vec_w + 3) / 4;
        variable l      : line;
        variable word   : std_logic_vector(4 * DIGITS - 1 downto 0);
        variable ndig   : natural;
        variable ended  : boolean;   -- the hex word has ended (whitespace after it)
        variable c      : character;
        variable nib    : integer;
        variable k      : positive;

        procedure bad(msg : string) is
        begin
            deallocate(err);
            write(err, "line " & integer'image(line_no) & ": " & msg);
        end procedure;
    begin
        assert vec'length = word'length
            report "read_hex_vector: vec must be 4 * ceil(vec_w / 4) bits" severity failure;
        got := false;
        deallocate(err);
        while not endfile(f) loop
            readline(f, l);
            line_no := line_no + 1;
            word    := (others => '0');
            ndig    := 0;
            ended   := false;
            k       := 1;
            while k <= l'length loop
                c := l(k);
                exit when c = '/' and k < l'length and l(k + 1) = '/';   -- comment
                case c is
                    when '0' to '9'    => nib := character'pos(c) - character'pos('0');
                    when 'a' to 'f'    => nib := character'pos(c) - character'pos('a') + 10;
                    when 'A' to 'F'    => nib := character'pos(c) - character'pos('A') + 10;
                    when ' ' | HT | CR => nib := -1;
                    when others =>
                        bad("character '" & c & "' is not a hex digit (0-9, a-f)");
                        return;
                end case;
                if nib < 0 then
                    ended := ndig > 0;
                elsif ended then
                    bad("more than one hex word (one vector per line)");
                    return;
                elsif ndig = DIGITS then
                    bad("more than " & integer'image(DIGITS) & " hex digits (VEC_W = " &
                        integer'image(vec_w) & ")");
                    return;
                else
                    word := word(word'high - 4 downto 0) & std_logic_vector(to_unsigned(nib, 4));
                    ndig := ndig + 1;
                end if;
                k := k + 1;
            end loop;
            deallocate(l);
            if ndig > 0 then
                if ndig /= DIGITS then
                    bad(integer'image(ndig) & " hex digits, expected " & integer'image(DIGITS) &
                        " (VEC_W = " & integer'image(vec_w) & ")");
                    return;
                end if;
                if word'high >= vec_w and unsigned(word(word'high downto vec_w)) /= 0 then
                    bad("bits above VEC_W = " & integer'image(vec_w) & " are set");
                    return;
                end if;
                vec := word;
                got := true;
                return;
            end if;
        end loop;
    end procedure read_hex_vector;

    procedure open_vectors(file f : text; name : string; count : natural; ok : out boolean) is
        variable status : file_open_status;
    begin
        ok := false;
        if count < 1 then
            print("error: COUNT must be at least 1");
            return;
        end if;
        file_open(status, f, name, read_mode);
        if status /= open_ok then
            print("error: cannot open the vector file " & name);
            return;
        end if;
        ok := true;
    end procedure open_vectors;

    procedure finish(name : string; count, sent, passed : natural; broken : boolean) is
        variable failed : natural := count - passed;
    begin
        if sent < count and not broken then
            print("error: the vector file " & name & " holds " & integer'image(sent) &
                  " vectors, fewer than COUNT = " & integer'image(count));
        end if;
        if broken and failed = 0 then
            failed := 1;
        end if;
        print(integer'image(passed) & " passed, " & integer'image(failed) & " failed");
        if failed /= 0 then
            std.env.stop(1);
        end if;
    end procedure finish;

    function hex(v : std_logic_vector) return string is
    begin
        return "0x" & to_hstring(v);
    end function hex;

    procedure print(msg : string) is
        variable l : line;
    begin
        write(l, msg);
        writeline(output, l);
    end procedure print;
end package body cs16_tb_pkg;
