cs16_tb_pkg.vhd
tb_cs16.vhd
tb_cs16_square.vhd
tb_cs16_mul.vhd
