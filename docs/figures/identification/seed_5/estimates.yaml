# hust parameters identified from /tmp/tmpb4u55whq/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 8526.075749928863  # +- 1.363e+04 N/m, NOT IDENTIFIABLE from this bag
lugre.sigma1: 1.9999999848294452  # +- 17.85 N s/m, NOT IDENTIFIABLE from this bag
lugre.positive.static_force: 54.802317634081376  # +- 1.357e+05 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 5.934765037687367  # +- 0.5667 N
lugre.positive.stribeck_velocity: 0.0052176893641728015  # +- 1.829 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 20.32600395605225  # +- 0.4681 N s/m
lugre.negative.static_force: 44.33252603395643  # +- 225.1 N, NOT IDENTIFIABLE from this bag
lugre.negative.coulomb_force: 4.724832590367137  # +- 1.524 N
lugre.negative.stribeck_velocity: 0.07499976655631234  # +- 0.1933 m/s, NOT IDENTIFIABLE from this bag
lugre.negative.viscous: 21.227709638663512  # +- 1.521 N s/m
valves.coefficient_supply: 6.009664726880218e-07  # +- 2.473e-09 m^2/V
valves.coefficient_exhaust: 6.391503975480812e-07  # +- 2.119e-09 m^2/V
cylinder.mass: 0.5046498680965311  # +- 0.003605 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.p1.offset: 111.263 +- 592 Pa
#   calibration.p1.gain: -0.000555321 +- 0.00243 1
#   calibration.p2.offset: 351.452 +- 645 Pa
#   calibration.p2.gain: -0.000532098 +- 0.00189 1
