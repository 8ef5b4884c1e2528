# hust parameters identified from /tmp/tmp2re_36kp/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 5299.213683187951  # +- 4758 N/m
lugre.sigma1: 1.489601842585276  # +- 11.46 N s/m, NOT IDENTIFIABLE from this bag
lugre.positive.static_force: 112.80489922976939  # +- 1.147e+05 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 4.755201493851028  # +- 1.105 N
lugre.positive.stribeck_velocity: 0.015201435831130603  # +- 2.088 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 22.307974408449148  # +- 1.012 N s/m
lugre.negative.static_force: 101.1257470120583  # +- 1288 N, NOT IDENTIFIABLE from this bag
lugre.negative.coulomb_force: 5.485327696130449  # +- 1.047 N
lugre.negative.stribeck_velocity: 0.05442235517124672  # +- 0.1897 m/s, NOT IDENTIFIABLE from this bag
lugre.negative.viscous: 22.021104944090773  # +- 1.347 N s/m
valves.coefficient_supply: 4.19546707170547e-07  # +- 5.089e-09 m^2/V
valves.coefficient_exhaust: 5.745812010093747e-07  # +- 2.332e-09 m^2/V
cylinder.mass: 0.5619102954078201  # +- 0.007801 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.p1.offset: -5203.78 +- 1.4e+03 Pa
#   calibration.p1.gain: 0.000998581 +- 0.00768 1, NOT IDENTIFIABLE from this bag
#   calibration.p2.offset: 4589.78 +- 1.22e+03 Pa
#   calibration.p2.gain: 0.00787712 +- 0.00627 1
