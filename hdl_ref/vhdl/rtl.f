cs16_pkg.vhd
cs16_delay.vhd
cs16_square.vhd
cs16_coef.vhd
cs16_pipeline.vhd
